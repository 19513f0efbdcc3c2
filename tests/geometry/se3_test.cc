#include "mavis/geometry/se3.h"

#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "lie_test_util.h"
#include "test_support.h"

namespace mavis {
namespace {

using ::mavis::testing::kTestAngles;
using ::mavis::testing::MatrixNear;
using ::mavis::testing::NumericJacobian;
using ::mavis::testing::PoseNear;
using ::mavis::testing::RandomPose;
using ::mavis::testing::RandomRotationVector;
using ::mavis::testing::UniformVector;
using Tangent = SE3d::Tangent;
using Matrix6d = SE3d::Matrix6d;

// A tangent vector with rotation angle `angle` and translation part up to 3 m.
Tangent RandomTangent(Rng& rng, double angle) {
  Tangent xi;
  xi.head<3>() = UniformVector<3>(rng, 3.0);
  xi.tail<3>() = RandomRotationVector(rng, angle);
  return xi;
}

template <typename F>
Matrix6d NumericTangentJacobian(const F& f) {
  return NumericJacobian([&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return f(d); },
                         Eigen::VectorXd::Zero(6));
}

TEST(SE3d, ComposeWithInverseIsIdentity) {
  Rng rng(/*seed=*/7);
  for (int i = 0; i < 200; ++i) {
    const SE3d T_a_b = RandomPose(rng);
    EXPECT_THAT(T_a_b * T_a_b.inverse(), PoseNear(SE3d(), 1e-14));
    EXPECT_THAT(T_a_b.inverse() * T_a_b, PoseNear(SE3d(), 1e-14));
    EXPECT_THAT(T_a_b.inverse().inverse(), PoseNear(T_a_b, 1e-14));
  }
}

TEST(SE3d, CompositionIsAssociativeAndMatchesMatrices) {
  Rng rng(/*seed=*/8);
  for (int i = 0; i < 200; ++i) {
    const SE3d a = RandomPose(rng);
    const SE3d b = RandomPose(rng);
    const SE3d c = RandomPose(rng);
    EXPECT_THAT((a * b) * c, PoseNear(a * (b * c), 1e-13));
    EXPECT_THAT((a * b).matrix(), MatrixNear((a.matrix() * b.matrix()).eval(), 1e-13));
    EXPECT_THAT(a.inverse().matrix(), MatrixNear(Eigen::Matrix4d(a.matrix().inverse()), 1e-13));
  }
}

TEST(SE3d, ActionMatchesMatrixAndEigenIsometry) {
  Rng rng(/*seed=*/9);
  for (int i = 0; i < 100; ++i) {
    const SE3d T_a_b = RandomPose(rng);
    const Eigen::Vector3d p_b = rng.Gaussian3(10.0);
    Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
    iso.linear() = T_a_b.rotation().quaternion().toRotationMatrix();
    iso.translation() = T_a_b.translation();
    EXPECT_THAT(T_a_b.matrix(), MatrixNear(iso.matrix(), 1e-15));
    EXPECT_THAT(T_a_b * p_b, MatrixNear((iso * p_b).eval(), 1e-13));
    EXPECT_THAT(T_a_b * p_b, MatrixNear((T_a_b.matrix3x4() * p_b.homogeneous()).eval(), 1e-13));
    const SE3d T_b_c = RandomPose(rng);
    EXPECT_THAT((T_a_b * T_b_c) * p_b, MatrixNear((T_a_b * (T_b_c * p_b)).eval(), 1e-12));
  }
}

TEST(SE3d, KnownTransform) {
  const SE3d T(SO3d::RotZ(std::numbers::pi / 2), Eigen::Vector3d(1, 2, 3));
  EXPECT_THAT(T * Eigen::Vector3d(1, 0, 0), MatrixNear(Eigen::Vector3d(1, 3, 3), 1e-15));
  EXPECT_THAT(T.inverse() * Eigen::Vector3d(1, 3, 3), MatrixNear(Eigen::Vector3d(1, 0, 0), 1e-15));
}

TEST(SE3d, FromMatrixRoundTrips) {
  Rng rng(/*seed=*/10);
  for (int i = 0; i < 100; ++i) {
    const SE3d T = RandomPose(rng);
    EXPECT_THAT(SE3d::FromMatrix(T.matrix()), PoseNear(T, 1e-14));
    EXPECT_THAT(SE3d::FromMatrix3x4(T.matrix3x4()), PoseNear(T, 1e-14));
  }
}

TEST(SE3d, ExpMatchesMatrixExponential) {
  Rng rng(/*seed=*/11);
  for (const double angle : kTestAngles) {
    for (int i = 0; i < 20; ++i) {
      const Tangent xi = RandomTangent(rng, angle);
      const Eigen::Matrix4d expected = SE3d::Hat(xi).exp();
      EXPECT_THAT(SE3d::Exp(xi).matrix(), MatrixNear(expected, 1e-13)) << "angle " << angle;
    }
  }
}

TEST(SE3d, ExpOfPureTranslationIsTranslation) {
  Tangent xi = Tangent::Zero();
  xi.head<3>() = Eigen::Vector3d(1, -2, 3);
  const SE3d T = SE3d::Exp(xi);
  EXPECT_THAT(T.translation(), MatrixNear(Eigen::Vector3d(1, -2, 3), 0.0));
  EXPECT_EQ(T.rotation().angle(), 0.0);
}

TEST(SE3d, LogOfExpIsIdentityAtAllTestAngles) {
  Rng rng(/*seed=*/12);
  for (const double angle : kTestAngles) {
    for (int i = 0; i < 50; ++i) {
      const Tangent xi = RandomTangent(rng, angle);
      const Tangent xi_back = SE3d::Exp(xi).Log();
      EXPECT_THAT(xi_back.tail<3>(), MatrixNear(xi.tail<3>().eval(), 1e-15 + 1e-14 * angle))
          << "angle " << angle;
      EXPECT_THAT(xi_back.head<3>(), MatrixNear(xi.head<3>().eval(), 1e-13)) << "angle " << angle;
    }
  }
}

TEST(SE3d, ExpOfLogIsIdentity) {
  Rng rng(/*seed=*/13);
  for (int i = 0; i < 200; ++i) {
    const SE3d T = RandomPose(rng);
    EXPECT_THAT(SE3d::Exp(T.Log()), PoseNear(T, 1e-13));
  }
}

TEST(SE3d, HatAndVee) {
  Rng rng(/*seed=*/14);
  for (int i = 0; i < 100; ++i) {
    const Tangent xi = RandomTangent(rng, rng.Uniform(0.0, 3.0));
    const Eigen::Vector3d p = rng.Gaussian3();
    EXPECT_THAT(SE3d::Vee(SE3d::Hat(xi)), MatrixNear(xi, 0.0));
    const Eigen::Vector4d moved = SE3d::Hat(xi) * p.homogeneous();
    EXPECT_THAT(moved.head<3>().eval(),
                MatrixNear((xi.tail<3>().cross(p) + xi.head<3>()).eval(), 1e-14));
    EXPECT_EQ(moved(3), 0.0);
  }
}

TEST(SE3d, AdjointConjugatesExp) {
  Rng rng(/*seed=*/15);
  for (int i = 0; i < 100; ++i) {
    const SE3d T = RandomPose(rng);
    const Tangent xi = RandomTangent(rng, rng.Uniform(0.0, 3.0));
    EXPECT_THAT(T * SE3d::Exp(xi) * T.inverse(), PoseNear(SE3d::Exp(T.Adjoint() * xi), 1e-12));
    EXPECT_THAT(SE3d::Hat(T.Adjoint() * xi),
                MatrixNear((T.matrix() * SE3d::Hat(xi) * T.inverse().matrix()).eval(), 1e-12));
  }
}

TEST(SE3d, AdjointIsAHomomorphism) {
  Rng rng(/*seed=*/16);
  for (int i = 0; i < 100; ++i) {
    const SE3d a = RandomPose(rng);
    const SE3d b = RandomPose(rng);
    EXPECT_THAT((a * b).Adjoint(), MatrixNear((a.Adjoint() * b.Adjoint()).eval(), 1e-12));
    EXPECT_THAT(a.inverse().Adjoint(), MatrixNear(Matrix6d(a.Adjoint().inverse()), 1e-12));
  }
}

TEST(SE3d, LeftAndRightJacobiansMatchNumericDifferentiation) {
  Rng rng(/*seed=*/17);
  for (const double angle : kTestAngles) {
    for (int i = 0; i < 10; ++i) {
      const Tangent xi = RandomTangent(rng, angle);
      const SE3d T_inv = SE3d::Exp(xi).inverse();
      // Exp(xi + d) = Exp(Jl d) Exp(xi) = Exp(xi) Exp(Jr d).
      const Matrix6d numeric_left = NumericTangentJacobian(
          [&](const Tangent& d) { return (SE3d::Exp(xi + d) * T_inv).Log(); });
      const Matrix6d numeric_right = NumericTangentJacobian(
          [&](const Tangent& d) { return (T_inv * SE3d::Exp(xi + d)).Log(); });
      EXPECT_THAT(SE3d::LeftJacobian(xi), MatrixNear(numeric_left, 1e-7)) << "angle " << angle;
      EXPECT_THAT(SE3d::RightJacobian(xi), MatrixNear(numeric_right, 1e-7)) << "angle " << angle;
    }
  }
}

TEST(SE3d, InverseJacobiansMatchNumericDifferentiation) {
  Rng rng(/*seed=*/18);
  for (const double angle : kTestAngles) {
    if (angle > 3.1) continue;  // the perturbed Log would wrap past pi
    for (int i = 0; i < 10; ++i) {
      const Tangent xi = RandomTangent(rng, angle);
      const SE3d T = SE3d::Exp(xi);
      // Log(Exp(d) Exp(xi)) = xi + Jl^-1 d and Log(Exp(xi) Exp(d)) = xi + Jr^-1 d.
      const Matrix6d numeric_left =
          NumericTangentJacobian([&](const Tangent& d) { return (SE3d::Exp(d) * T).Log(); });
      const Matrix6d numeric_right =
          NumericTangentJacobian([&](const Tangent& d) { return (T * SE3d::Exp(d)).Log(); });
      EXPECT_THAT(SE3d::LeftJacobianInverse(xi), MatrixNear(numeric_left, 1e-7))
          << "angle " << angle;
      EXPECT_THAT(SE3d::RightJacobianInverse(xi), MatrixNear(numeric_right, 1e-7))
          << "angle " << angle;
    }
  }
}

TEST(SE3d, JacobiansTimesInversesAreIdentity) {
  Rng rng(/*seed=*/19);
  const Matrix6d I = Matrix6d::Identity();
  for (const double angle : kTestAngles) {
    for (int i = 0; i < 20; ++i) {
      const Tangent xi = RandomTangent(rng, angle);
      EXPECT_THAT((SE3d::LeftJacobian(xi) * SE3d::LeftJacobianInverse(xi)).eval(),
                  MatrixNear(I, 1e-12))
          << "angle " << angle;
      EXPECT_THAT((SE3d::RightJacobian(xi) * SE3d::RightJacobianInverse(xi)).eval(),
                  MatrixNear(I, 1e-12))
          << "angle " << angle;
    }
  }
}

TEST(SE3d, LeftJacobianIsAdjointTimesRightJacobian) {
  Rng rng(/*seed=*/20);
  for (const double angle : kTestAngles) {
    const Tangent xi = RandomTangent(rng, angle);
    EXPECT_THAT(SE3d::LeftJacobian(xi),
                MatrixNear((SE3d::Exp(xi).Adjoint() * SE3d::RightJacobian(xi)).eval(), 1e-12))
        << "angle " << angle;
  }
}

TEST(SE3d, JacobiansAreContinuousAcrossTheSeriesSwitch) {
  Rng rng(/*seed=*/21);
  Tangent xi = RandomTangent(rng, 1.0);
  for (const double angle : {1e-5, 0.1}) {  // the switch points of so3.cc and se3.cc
    Tangent below = xi;
    Tangent above = xi;
    below.tail<3>() *= angle * (1.0 - 1e-15);
    above.tail<3>() *= angle * (1.0 + 1e-15);
    EXPECT_THAT(SE3d::LeftJacobian(below), MatrixNear(SE3d::LeftJacobian(above), 1e-14));
    EXPECT_THAT(SE3d::LeftJacobianInverse(below),
                MatrixNear(SE3d::LeftJacobianInverse(above), 1e-14));
  }
}

TEST(SE3d, InterpolateHitsEndpointsAndMidpoint) {
  Rng rng(/*seed=*/22);
  for (int i = 0; i < 100; ++i) {
    const SE3d a = RandomPose(rng);
    const SE3d b = RandomPose(rng);
    EXPECT_THAT(SE3d::Interpolate(a, b, 0.0), PoseNear(a, 1e-13));
    EXPECT_THAT(SE3d::Interpolate(a, b, 1.0), PoseNear(b, 1e-12));
    const SE3d mid = SE3d::Interpolate(a, b, 0.5);
    EXPECT_THAT(a.inverse() * mid, PoseNear(mid.inverse() * b, 1e-12));
    // The rotation follows the SO(3) geodesic.
    EXPECT_THAT(mid.rotation(),
                PoseNear(SO3d::Interpolate(a.rotation(), b.rotation(), 0.5), 1e-13));
  }
}

TEST(SE3d, InterpolateWithoutRotationIsLinearInTranslation) {
  const SO3d R = SO3d::RotY(0.4);
  const SE3d a(R, Eigen::Vector3d(1, 2, 3));
  const SE3d b(R, Eigen::Vector3d(-3, 0, 5));
  const SE3d T = SE3d::Interpolate(a, b, 0.25);
  EXPECT_THAT(T.translation(), MatrixNear(Eigen::Vector3d(0, 1.5, 3.5), 1e-14));
  EXPECT_THAT(T.rotation(), PoseNear(R, 1e-15));
}

}  // namespace
}  // namespace mavis
