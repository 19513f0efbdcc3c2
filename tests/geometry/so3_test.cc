#include "mavis/geometry/so3.h"

#include <cmath>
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
using ::mavis::testing::RandomRotation;
using ::mavis::testing::RandomRotationVector;
using ::mavis::testing::RandomUnitVector;

constexpr double kPi = std::numbers::pi;

// Numeric Jacobian of a function of a 3-vector returning an SO3d, mapped back through Log
// relative to its value at zero (so the result lives in the tangent space).
template <typename F>
Eigen::Matrix3d NumericTangentJacobian(const F& f) {
  return NumericJacobian([&](const Eigen::VectorXd& d) -> Eigen::VectorXd { return f(d); },
                         Eigen::VectorXd::Zero(3));
}

TEST(SO3d, DefaultIsIdentity) {
  EXPECT_THAT(SO3d().matrix(), MatrixNear(Eigen::Matrix3d::Identity(), 0.0));
  EXPECT_EQ(SO3d().angle(), 0.0);
}

TEST(SO3d, ComposeWithInverseIsIdentity) {
  Rng rng(/*seed=*/1);
  for (int i = 0; i < 200; ++i) {
    const SO3d R = RandomRotation(rng);
    EXPECT_THAT(R * R.inverse(), PoseNear(SO3d(), 1e-14));
    EXPECT_THAT(R.inverse() * R, PoseNear(SO3d(), 1e-14));
    EXPECT_THAT(R.inverse().inverse(), PoseNear(R, 0.0));
  }
}

TEST(SO3d, CompositionIsAssociativeAndMatchesMatrices) {
  Rng rng(/*seed=*/2);
  for (int i = 0; i < 200; ++i) {
    const SO3d a = RandomRotation(rng);
    const SO3d b = RandomRotation(rng);
    const SO3d c = RandomRotation(rng);
    EXPECT_THAT((a * b) * c, PoseNear(a * (b * c), 1e-14));
    EXPECT_THAT((a * b).matrix(), MatrixNear(a.matrix() * b.matrix(), 1e-14));
    EXPECT_THAT(a.inverse().matrix(), MatrixNear(a.matrix().transpose(), 1e-15));
  }
}

TEST(SO3d, ActionMatchesMatrix) {
  Rng rng(/*seed=*/3);
  for (int i = 0; i < 100; ++i) {
    const SO3d R = RandomRotation(rng);
    const Eigen::Vector3d p = rng.Gaussian3(10.0);
    EXPECT_THAT(R * p, MatrixNear(R.matrix() * p, 1e-13));
  }
}

TEST(SO3d, MatrixIsOrthonormal) {
  Rng rng(/*seed=*/4);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Matrix3d R = RandomRotation(rng).matrix();
    EXPECT_THAT(R * R.transpose(), MatrixNear(Eigen::Matrix3d::Identity(), 4e-15));
    EXPECT_NEAR(R.determinant(), 1.0, 4e-15);
  }
}

TEST(SO3d, ElementaryRotationsHaveKnownAction) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  EXPECT_THAT(SO3d::RotZ(kPi / 2) * x, MatrixNear(y, 1e-15));
  EXPECT_THAT(SO3d::RotX(kPi / 2) * y, MatrixNear(z, 1e-15));
  EXPECT_THAT(SO3d::RotY(kPi / 2) * z, MatrixNear(x, 1e-15));
  EXPECT_NEAR(SO3d::RotX(0.3).angle(), 0.3, 1e-15);
  EXPECT_NEAR(SO3d::RotX(-0.3).angle(), 0.3, 1e-15);
}

TEST(SO3d, ConstructorNormalisesAndIgnoresQuaternionSign) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const SO3d R(Eigen::Quaterniond(2.0 * q.coeffs()));
  EXPECT_NEAR(R.quaternion().norm(), 1.0, 1e-15);
  EXPECT_THAT(R.matrix(), MatrixNear(q.toRotationMatrix(), 1e-15));
  const SO3d R_neg(Eigen::Quaterniond(-q.coeffs()));
  EXPECT_THAT(R_neg.Log(), MatrixNear(R.Log(), 1e-15));
}

TEST(SO3d, LongProductChainsStayUnit) {
  Rng rng(/*seed=*/5);
  SO3d R;
  for (int i = 0; i < 10000; ++i) R = R * SO3d::Exp(rng.Gaussian3(0.1));
  EXPECT_NEAR(R.quaternion().norm(), 1.0, 1e-15);
}

TEST(SO3d, FromMatrixRoundTrips) {
  Rng rng(/*seed=*/6);
  for (int i = 0; i < 100; ++i) {
    const SO3d R = RandomRotation(rng);
    EXPECT_THAT(SO3d::FromMatrix(R.matrix()), PoseNear(R, 1e-14));
  }
}

TEST(SO3d, ExpMatchesEigenAngleAxisAndMatrixExponential) {
  Rng rng(/*seed=*/7);
  for (const double angle : kTestAngles) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d axis = RandomUnitVector(rng);
      const Eigen::Vector3d w = angle * axis;
      const Eigen::Matrix3d R = SO3d::Exp(w).matrix();
      EXPECT_THAT(R, MatrixNear(Eigen::AngleAxisd(angle, axis).toRotationMatrix(), 1e-15))
          << "angle " << angle;
      EXPECT_THAT(R, MatrixNear(Eigen::Matrix3d(SO3d::Hat(w).exp()), 1e-14)) << "angle " << angle;
    }
  }
}

TEST(SO3d, LogOfExpIsIdentityAtAllTestAngles) {
  Rng rng(/*seed=*/8);
  for (const double angle : kTestAngles) {
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d w = RandomRotationVector(rng, angle);
      const Eigen::Vector3d w_back = SO3d::Exp(w).Log();
      // Relative accuracy matters at tiny angles: an absolute 1e-15 would accept Log = 0.
      EXPECT_LE((w_back - w).norm(), 1e-15 + 1e-14 * angle) << "angle " << angle;
      EXPECT_NEAR(SO3d::Exp(w).angle(), angle, 1e-15 + 1e-14 * angle);
    }
  }
}

TEST(SO3d, ExpOfLogIsIdentity) {
  Rng rng(/*seed=*/9);
  for (int i = 0; i < 200; ++i) {
    const SO3d R = RandomRotation(rng);
    const Eigen::Vector3d w = R.Log();
    EXPECT_LE(w.norm(), kPi + 1e-15);
    EXPECT_THAT(SO3d::Exp(w), PoseNear(R, 1e-14));
  }
}

TEST(SO3d, LogAtExactlyPiGivesAngleOfPi) {
  Rng rng(/*seed=*/10);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d axis = RandomUnitVector(rng);
    const SO3d R = SO3d::Exp(kPi * axis);
    const Eigen::Vector3d w = R.Log();
    EXPECT_NEAR(w.norm(), kPi, 1e-14);
    EXPECT_NEAR(std::abs(w.normalized().dot(axis)), 1.0, 1e-14);
    EXPECT_THAT(SO3d::Exp(w), PoseNear(R, 1e-14));
  }
}

TEST(SO3d, LogWrapsAnglesBeyondPi) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
  const Eigen::Vector3d w = SO3d::Exp((kPi + 0.25) * axis).Log();
  EXPECT_THAT(w, MatrixNear((-(kPi - 0.25) * axis).eval(), 1e-14));
}

TEST(SO3d, HatIsCrossProductAndVeeInvertsIt) {
  Rng rng(/*seed=*/11);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d v = rng.Gaussian3();
    const Eigen::Vector3d u = rng.Gaussian3();
    const Eigen::Matrix3d V = SO3d::Hat(v);
    EXPECT_THAT(V * u, MatrixNear(v.cross(u), 1e-15));
    EXPECT_THAT(V.transpose(), MatrixNear((-V).eval(), 0.0));
    EXPECT_THAT(SO3d::Vee(V), MatrixNear(v, 0.0));
  }
}

TEST(SO3d, AdjointConjugatesExp) {
  Rng rng(/*seed=*/12);
  for (int i = 0; i < 100; ++i) {
    const SO3d R = RandomRotation(rng);
    const Eigen::Vector3d w = rng.Gaussian3();
    EXPECT_THAT(R * SO3d::Exp(w) * R.inverse(), PoseNear(SO3d::Exp(R.Adjoint() * w), 1e-14));
    EXPECT_THAT(SO3d::Hat(R.Adjoint() * w),
                MatrixNear((R.matrix() * SO3d::Hat(w) * R.matrix().transpose()).eval(), 1e-14));
  }
}

TEST(SO3d, LeftJacobianMatchesNumericDifferentiation) {
  Rng rng(/*seed=*/13);
  for (const double angle : kTestAngles) {
    for (int i = 0; i < 10; ++i) {
      const Eigen::Vector3d w = RandomRotationVector(rng, angle);
      const SO3d R_inv = SO3d::Exp(w).inverse();
      // Exp(w + d) = Exp(Jl d) Exp(w).
      const Eigen::Matrix3d numeric = NumericTangentJacobian(
          [&](const Eigen::Vector3d& d) { return (SO3d::Exp(w + d) * R_inv).Log(); });
      EXPECT_THAT(SO3d::LeftJacobian(w), MatrixNear(numeric, 1e-8)) << "angle " << angle;
    }
  }
}

TEST(SO3d, RightJacobianMatchesNumericDifferentiation) {
  Rng rng(/*seed=*/14);
  for (const double angle : kTestAngles) {
    for (int i = 0; i < 10; ++i) {
      const Eigen::Vector3d w = RandomRotationVector(rng, angle);
      const SO3d R_inv = SO3d::Exp(w).inverse();
      // Exp(w + d) = Exp(w) Exp(Jr d).
      const Eigen::Matrix3d numeric = NumericTangentJacobian(
          [&](const Eigen::Vector3d& d) { return (R_inv * SO3d::Exp(w + d)).Log(); });
      EXPECT_THAT(SO3d::RightJacobian(w), MatrixNear(numeric, 1e-8)) << "angle " << angle;
    }
  }
}

TEST(SO3d, InverseJacobiansMatchNumericDifferentiation) {
  Rng rng(/*seed=*/15);
  for (const double angle : kTestAngles) {
    // Beyond ~pi - h the perturbed Log wraps to the other side and the difference is meaningless.
    if (angle > 3.1) continue;
    for (int i = 0; i < 10; ++i) {
      const Eigen::Vector3d w = RandomRotationVector(rng, angle);
      const SO3d R = SO3d::Exp(w);
      // Log(Exp(d) Exp(w)) = w + Jl^-1 d and Log(Exp(w) Exp(d)) = w + Jr^-1 d.
      const Eigen::Matrix3d numeric_left = NumericTangentJacobian(
          [&](const Eigen::Vector3d& d) { return (SO3d::Exp(d) * R).Log(); });
      const Eigen::Matrix3d numeric_right = NumericTangentJacobian(
          [&](const Eigen::Vector3d& d) { return (R * SO3d::Exp(d)).Log(); });
      EXPECT_THAT(SO3d::LeftJacobianInverse(w), MatrixNear(numeric_left, 1e-8))
          << "angle " << angle;
      EXPECT_THAT(SO3d::RightJacobianInverse(w), MatrixNear(numeric_right, 1e-8))
          << "angle " << angle;
    }
  }
}

TEST(SO3d, JacobiansTimesInversesAreIdentity) {
  Rng rng(/*seed=*/16);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  for (const double angle : kTestAngles) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d w = RandomRotationVector(rng, angle);
      EXPECT_THAT((SO3d::LeftJacobian(w) * SO3d::LeftJacobianInverse(w)).eval(),
                  MatrixNear(I, 1e-13))
          << "angle " << angle;
      EXPECT_THAT((SO3d::RightJacobian(w) * SO3d::RightJacobianInverse(w)).eval(),
                  MatrixNear(I, 1e-13))
          << "angle " << angle;
    }
  }
}

TEST(SO3d, JacobianIdentities) {
  Rng rng(/*seed=*/17);
  for (const double angle : kTestAngles) {
    const Eigen::Vector3d w = RandomRotationVector(rng, angle);
    const Eigen::Matrix3d Jl = SO3d::LeftJacobian(w);
    const Eigen::Matrix3d Jr = SO3d::RightJacobian(w);
    EXPECT_THAT(Jr, MatrixNear(Jl.transpose(), 1e-15));
    EXPECT_THAT(Jl, MatrixNear((SO3d::Exp(w).matrix() * Jr).eval(), 1e-14));
    // Jl w = w: the axis is invariant.
    EXPECT_THAT((Jl * w).eval(), MatrixNear(w, 1e-15));
  }
}

TEST(SO3d, JacobiansAreContinuousAcrossTheSeriesSwitch) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.4, 0.5).normalized();
  const double angle = 1e-5;  // kSmallAngle in so3.cc
  const Eigen::Vector3d below = angle * (1.0 - 1e-15) * axis;
  const Eigen::Vector3d above = angle * (1.0 + 1e-15) * axis;
  EXPECT_THAT(SO3d::LeftJacobian(below), MatrixNear(SO3d::LeftJacobian(above), 1e-15));
  EXPECT_THAT(SO3d::LeftJacobianInverse(below),
              MatrixNear(SO3d::LeftJacobianInverse(above), 1e-15));
  EXPECT_THAT(SO3d::Exp(below).Log(), MatrixNear(below, 1e-20));
  EXPECT_THAT(SO3d::Exp(above).Log(), MatrixNear(above, 1e-20));
}

TEST(SO3d, InterpolateHitsEndpointsAndMidpoint) {
  Rng rng(/*seed=*/18);
  for (int i = 0; i < 100; ++i) {
    const SO3d a = RandomRotation(rng);
    const SO3d b = RandomRotation(rng);
    EXPECT_THAT(SO3d::Interpolate(a, b, 0.0), PoseNear(a, 1e-14));
    EXPECT_THAT(SO3d::Interpolate(a, b, 1.0), PoseNear(b, 1e-14));
    const SO3d mid = SO3d::Interpolate(a, b, 0.5);
    // The midpoint halves the relative rotation: a^-1 mid = mid^-1 b.
    EXPECT_THAT(a.inverse() * mid, PoseNear(mid.inverse() * b, 1e-14));
    EXPECT_NEAR((a.inverse() * mid).angle(), 0.5 * (a.inverse() * b).angle(), 1e-14);
  }
}

TEST(SO3d, InterpolateMatchesEigenSlerp) {
  Rng rng(/*seed=*/19);
  for (int i = 0; i < 100; ++i) {
    const SO3d a = RandomRotation(rng);
    const SO3d b = RandomRotation(rng);
    const double alpha = rng.Uniform();
    const SO3d slerp(a.quaternion().slerp(alpha, b.quaternion()));
    EXPECT_THAT(SO3d::Interpolate(a, b, alpha), PoseNear(slerp, 1e-13));
  }
}

}  // namespace
}  // namespace mavis
