#include "mavis/geometry/sim3.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "lie_test_util.h"
#include "test_support.h"

namespace mavis {
namespace {

using ::mavis::testing::kTestAngles;
using ::mavis::testing::MatrixNear;
using ::mavis::testing::PoseNear;
using ::mavis::testing::RandomPose;
using ::mavis::testing::RandomRotationVector;
using ::mavis::testing::RandomSim3;
using ::mavis::testing::UniformVector;
using ::testing::HasSubstr;
using Tangent = Sim3d::Tangent;

// sigma values around the branches of SimilarityW: tiny, and |sigma + i theta| near 1 (series
// inside the unit disc, closed forms outside).
constexpr double kTestSigmas[] = {0.0,    1e-13,  1e-9,    1e-6,    1e-3, 0.3,
                                  0.9999, 1.0001, -0.9999, -1.0001, 2.0,  -3.0};

Tangent MakeTangent(const Eigen::Vector3d& rho, const Eigen::Vector3d& phi, double sigma) {
  Tangent xi;
  xi << rho, phi, sigma;
  return xi;
}

// The 4x4 Lie-algebra matrix [[phi^ + sigma I, rho], [0, 0]], whose matrix exponential is an
// independent reference for Sim3d::Exp.
Eigen::Matrix4d Sim3Hat(const Tangent& xi) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.topLeftCorner<3, 3>() = SO3d::Hat(xi.segment<3>(3)) + xi(6) * Eigen::Matrix3d::Identity();
  m.topRightCorner<3, 1>() = xi.head<3>();
  return m;
}

TEST(Sim3d, RejectsNonPositiveScale) {
  EXPECT_THAT([] { Sim3d(0.0, SO3d(), Eigen::Vector3d::Zero()); },
              ::testing::ThrowsMessage<std::logic_error>(HasSubstr("scale")));
  EXPECT_THROW(Sim3d(-1.0, SO3d(), Eigen::Vector3d::Zero()), std::logic_error);
  EXPECT_THROW(Sim3d(std::nan(""), SO3d(), Eigen::Vector3d::Zero()), std::logic_error);
}

TEST(Sim3d, KnownAction) {
  const Sim3d S(2.0, SO3d::RotZ(std::numbers::pi / 2), Eigen::Vector3d(1, 0, 0));
  EXPECT_THAT(S * Eigen::Vector3d(1, 0, 0), MatrixNear(Eigen::Vector3d(1, 2, 0), 1e-15));
  EXPECT_THAT(S.inverse() * Eigen::Vector3d(1, 2, 0), MatrixNear(Eigen::Vector3d(1, 0, 0), 1e-15));
}

TEST(Sim3d, ComposeWithInverseIsIdentity) {
  Rng rng(/*seed=*/31);
  for (int i = 0; i < 200; ++i) {
    const Sim3d S = RandomSim3(rng);
    EXPECT_THAT(S * S.inverse(), PoseNear(Sim3d(), 1e-13));
    EXPECT_THAT(S.inverse() * S, PoseNear(Sim3d(), 1e-13));
    EXPECT_NEAR((S * S.inverse()).scale(), 1.0, 1e-15);
  }
}

TEST(Sim3d, CompositionIsAssociativeAndMatchesMatrices) {
  Rng rng(/*seed=*/32);
  for (int i = 0; i < 200; ++i) {
    const Sim3d a = RandomSim3(rng);
    const Sim3d b = RandomSim3(rng);
    const Sim3d c = RandomSim3(rng);
    EXPECT_THAT((a * b) * c, PoseNear(a * (b * c), 1e-12));
    EXPECT_THAT((a * b).matrix(), MatrixNear((a.matrix() * b.matrix()).eval(), 1e-12));
    EXPECT_THAT(a.inverse().matrix(), MatrixNear(Eigen::Matrix4d(a.matrix().inverse()), 1e-12));
  }
}

TEST(Sim3d, ActionMatchesMatrix) {
  Rng rng(/*seed=*/33);
  for (int i = 0; i < 100; ++i) {
    const Sim3d S = RandomSim3(rng);
    const Sim3d S2 = RandomSim3(rng);
    const Eigen::Vector3d p = rng.Gaussian3(10.0);
    const Eigen::Vector4d expected = S.matrix() * p.homogeneous();
    EXPECT_THAT(S * p, MatrixNear(expected.head<3>().eval(), 1e-12));
    EXPECT_THAT(S * p, MatrixNear((S.scale() * (S.rotation() * p) + S.translation()).eval(), 0.0));
    EXPECT_THAT((S * S2) * p, MatrixNear((S * (S2 * p)).eval(), 1e-12));
  }
}

TEST(Sim3d, FromSE3HasUnitScaleAndTheSameLog) {
  Rng rng(/*seed=*/34);
  for (int i = 0; i < 100; ++i) {
    const SE3d T = RandomPose(rng);
    const Sim3d S(T);
    const Eigen::Vector3d p = rng.Gaussian3();
    EXPECT_EQ(S.scale(), 1.0);
    EXPECT_THAT(S * p, MatrixNear((T * p).eval(), 1e-15));
    const Tangent xi = S.Log();
    EXPECT_THAT(xi.head<6>().eval(), MatrixNear(T.Log(), 1e-12));
    EXPECT_EQ(xi(6), 0.0);
  }
}

TEST(Sim3d, ExpMatchesMatrixExponential) {
  Rng rng(/*seed=*/35);
  for (const double angle : kTestAngles) {
    for (const double sigma : kTestSigmas) {
      for (int i = 0; i < 5; ++i) {
        const Tangent xi =
            MakeTangent(UniformVector<3>(rng, 3.0), RandomRotationVector(rng, angle), sigma);
        const Eigen::Matrix4d expected = Sim3Hat(xi).exp();
        EXPECT_THAT(Sim3d::Exp(xi).matrix(), MatrixNear(expected, 1e-12))
            << "angle " << angle << " sigma " << sigma;
      }
    }
  }
}

TEST(Sim3d, LogOfExpIsIdentity) {
  Rng rng(/*seed=*/36);
  for (const double angle : kTestAngles) {
    for (const double sigma : kTestSigmas) {
      for (int i = 0; i < 5; ++i) {
        const Tangent xi =
            MakeTangent(UniformVector<3>(rng, 3.0), RandomRotationVector(rng, angle), sigma);
        const Tangent xi_back = Sim3d::Exp(xi).Log();
        EXPECT_THAT(xi_back, MatrixNear(xi, 1e-12)) << "angle " << angle << " sigma " << sigma;
      }
    }
  }
}

TEST(Sim3d, ExpOfLogIsIdentity) {
  Rng rng(/*seed=*/37);
  for (int i = 0; i < 200; ++i) {
    const Sim3d S = RandomSim3(rng);
    EXPECT_THAT(Sim3d::Exp(S.Log()), PoseNear(S, 1e-12));
    EXPECT_NEAR(Sim3d::Exp(S.Log()).scale(), S.scale(), 1e-14);
  }
}

TEST(Sim3d, AdjointConjugatesExp) {
  Rng rng(/*seed=*/38);
  for (int i = 0; i < 100; ++i) {
    const Sim3d S = RandomSim3(rng);
    const Tangent xi =
        MakeTangent(UniformVector<3>(rng, 2.0), RandomRotationVector(rng, rng.Uniform(0.0, 3.0)),
                    rng.Uniform(-1.0, 1.0));
    EXPECT_THAT(S * Sim3d::Exp(xi) * S.inverse(), PoseNear(Sim3d::Exp(S.Adjoint() * xi), 1e-11));
    EXPECT_THAT(Sim3Hat(S.Adjoint() * xi),
                MatrixNear((S.matrix() * Sim3Hat(xi) * S.inverse().matrix()).eval(), 1e-12));
  }
}

TEST(Sim3d, TransformPoseMapsPositionsAndRotations) {
  Rng rng(/*seed=*/39);
  for (int i = 0; i < 100; ++i) {
    const Sim3d S_world_map = RandomSim3(rng);
    const SE3d T_map_body = RandomPose(rng);
    const SE3d T_world_body = S_world_map.TransformPose(T_map_body);
    // The body origin moves through the similarity; the orientation only through its rotation.
    EXPECT_THAT(T_world_body.translation(),
                MatrixNear((S_world_map * T_map_body.translation()).eval(), 1e-12));
    EXPECT_THAT(T_world_body.rotation(),
                PoseNear(S_world_map.rotation() * T_map_body.rotation(), 1e-14));
    // A point at metric offset p_body: in map units it is p_body / s.
    const Eigen::Vector3d p_body = rng.Gaussian3();
    EXPECT_THAT(
        T_world_body * p_body,
        MatrixNear((S_world_map * (T_map_body * (p_body / S_world_map.scale()))).eval(), 1e-12));
  }
}

TEST(Sim3d, TransformPoseScalesRelativeTranslations) {
  Rng rng(/*seed=*/40);
  for (int i = 0; i < 100; ++i) {
    const Sim3d S = RandomSim3(rng);
    const SE3d T1 = RandomPose(rng);
    const SE3d T2 = RandomPose(rng);
    const SE3d relative_map = T1.inverse() * T2;
    const SE3d relative_world = S.TransformPose(T1).inverse() * S.TransformPose(T2);
    EXPECT_THAT(relative_world.rotation(), PoseNear(relative_map.rotation(), 1e-13));
    EXPECT_THAT(relative_world.translation(),
                MatrixNear((S.scale() * relative_map.translation()).eval(), 1e-12));
  }
}

TEST(Sim3d, TransformPoseWithIdentityIsUnchanged) {
  Rng rng(/*seed=*/41);
  const SE3d T = RandomPose(rng);
  EXPECT_THAT(Sim3d().TransformPose(T), PoseNear(T, 0.0));
}

}  // namespace
}  // namespace mavis
