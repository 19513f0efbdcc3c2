// Homography in geometry: the estimator on a plane with outliers and the decomposition into
// (R, t/d, n) with the impossible solutions removed. (The DLT, Jacobian and refinement cases
// live in tests/vo/homography_estimator_test.cc, which runs the same code through vo's names.)

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/geometry/homography.h"
#include "test_support.h"
#include "two_view_scene.h"

namespace mavis {
namespace {

using ::testing::HasSubstr;
using testing::kFocalPx;
using testing::MakePlanarScene;
using testing::TwoViewScene;

Eigen::Matrix3d TrueH(const TwoViewScene& scene, const Eigen::Vector3d& n, double d) {
  return scene.T_2_1.rotation().matrix() + scene.T_2_1.translation() * n.transpose() / d;
}

// Does one of the motions match (R, t/d, n)?
bool Contains(const std::vector<HomographyMotion>& motions, const SE3d& T_2_1,
              const Eigen::Vector3d& n, double d, double tol) {
  for (const HomographyMotion& m : motions) {
    if ((m.T_2_1.rotation().matrix() - T_2_1.rotation().matrix()).norm() < tol &&
        (m.T_2_1.translation() - T_2_1.translation() / d).norm() < tol &&
        (m.normal_1 - n).norm() < tol) {
      return true;
    }
  }
  return false;
}

TEST(DecomposeHomography, RecoversMotionAndPlaneFromExactH) {
  Rng rng(/*seed=*/31);
  for (int trial = 0; trial < 100; ++trial) {
    const SE3d T_2_1(SO3d::Exp(rng.Gaussian3(0.2)), rng.Gaussian3(0.3));
    const Eigen::Vector3d n =
        Eigen::Vector3d(rng.Gaussian(0, 0.3), rng.Gaussian(0, 0.3), 1.0).normalized();
    const double d = rng.Uniform(1.0, 5.0);
    const Eigen::Matrix3d H = T_2_1.rotation().matrix() + T_2_1.translation() * n.transpose() / d;
    // Any scale and sign.
    const double s = trial % 2 ? -2.5 : 0.3;
    const std::vector<HomographyMotion> motions = DecomposeHomography(s * H);
    EXPECT_GE(motions.size(), 1u);
    EXPECT_LE(motions.size(), 4u) << "n_z > 0 keeps half of the 8";
    EXPECT_TRUE(Contains(motions, T_2_1, n, d, 1e-8)) << trial;
    for (const HomographyMotion& m : motions) {
      EXPECT_GT(m.normal_1.z(), 0.0);
      const Eigen::Matrix3d Hm =
          m.T_2_1.rotation().matrix() + m.T_2_1.translation() * m.normal_1.transpose();
      // Every motion reproduces H up to its scale.
      EXPECT_LT(
          std::min((Hm / Hm.norm() - H / H.norm()).norm(), (Hm / Hm.norm() + H / H.norm()).norm()),
          1e-9);
    }
  }
}

TEST(DecomposeHomography, PointsLeaveAtMostTwoAndKeepTheTruth) {
  Rng rng(/*seed=*/32);
  for (int trial = 0; trial < 20; ++trial) {
    const SE3d T_2_1(SO3d::Exp(rng.Gaussian3(0.1)), rng.Gaussian3(0.3));
    const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.1, 1.0).normalized();
    const TwoViewScene scene = MakePlanarScene(rng, 50, T_2_1, n, 3.0);
    const std::vector<HomographyMotion> motions =
        DecomposeHomography(TrueH(scene, n, 3.0), scene.x1);
    EXPECT_GE(motions.size(), 1u);
    EXPECT_LE(motions.size(), 2u);
    EXPECT_TRUE(Contains(motions, T_2_1, n, 3.0, 1e-8)) << trial;
  }
}

TEST(DecomposeHomography, PureRotationHasNoTranslation) {
  const SO3d R = SO3d::Exp(Eigen::Vector3d(0.1, -0.2, 0.05));
  const std::vector<HomographyMotion> motions = DecomposeHomography(2.0 * R.matrix());
  ASSERT_EQ(motions.size(), 1u);
  EXPECT_THAT(motions[0].T_2_1.rotation().matrix(), testing::MatrixNear(R.matrix(), 1e-12));
  EXPECT_LT(motions[0].T_2_1.translation().norm(), 1e-12);
}

TEST(DecomposeHomography, RejectsNonFiniteAndSingular) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(DecomposeHomography(H).empty());
  EXPECT_TRUE(DecomposeHomography(Eigen::Matrix3d::Zero()).empty());
  Eigen::Matrix3d rank2 = Eigen::Matrix3d::Identity();
  rank2(2, 2) = 0.0;
  EXPECT_TRUE(DecomposeHomography(rank2).empty());
}

TEST(HomographyEstimator, PlaneWithOutliersThenDecompositionGivesTheMotion) {
  Rng rng(/*seed=*/33);
  const SE3d T_2_1(SO3d::Exp(Eigen::Vector3d(0.05, -0.1, 0.02)), Eigen::Vector3d(0.4, 0.1, 0.1));
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.3, 1.0).normalized();
  TwoViewScene scene = MakePlanarScene(rng, 200, T_2_1, n, 2.0);
  const std::vector<char> outlier = testing::Corrupt(rng, &scene, 1.0, 0.4);
  const HomographyEstimator estimator({.inlier_threshold = 3.0 / kFocalPx, .seed = 3});
  const HomographyResult result = estimator.Estimate(scene.x1, scene.x2);
  ASSERT_TRUE(result.success) << result.message;
  int kept_out = 0;
  for (size_t i = 0; i < outlier.size(); ++i) kept_out += outlier[i] && result.inlier_mask[i];
  EXPECT_LE(kept_out, 3);
  std::vector<Eigen::Vector2d> in1;
  for (size_t i = 0; i < outlier.size(); ++i) {
    if (result.inlier_mask[i]) in1.push_back(scene.x1[i]);
  }
  const std::vector<HomographyMotion> motions = DecomposeHomography(result.H, in1);
  ASSERT_FALSE(motions.empty());
  double best_rot = 1e9, best_t = 1e9, best_n = 1e9;
  for (const HomographyMotion& m : motions) {
    const double e_rot = testing::RotationErrorDeg(m.T_2_1.rotation(), T_2_1.rotation());
    if (e_rot < best_rot) {
      best_rot = e_rot;
      best_t = (m.T_2_1.translation() - T_2_1.translation() / 2.0).norm();
      best_n = testing::DirectionErrorDeg(m.normal_1, n);
    }
  }
  EXPECT_LT(best_rot, 0.3);
  EXPECT_LT(best_t, 0.01);  // |t/d| = 0.21
  EXPECT_LT(best_n, 3.0);
}

TEST(HomographyEstimator, NonFiniteInputIsAFailureNotACrash) {
  Rng rng(/*seed=*/34);
  TwoViewScene scene = MakePlanarScene(rng, 30, SE3d(SO3d(), Eigen::Vector3d(0.2, 0, 0)),
                                       Eigen::Vector3d::UnitZ(), 2);
  scene.x1[4].x() = std::numeric_limits<double>::infinity();
  const HomographyResult result = HomographyEstimator().Estimate(scene.x1, scene.x2);
  EXPECT_FALSE(result.success);
  EXPECT_THAT(result.message, HasSubstr("correspondence 4 is not finite"));
}

}  // namespace
}  // namespace mavis
