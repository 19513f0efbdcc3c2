// Two-view initialisation: model selection (H on a plane, E on a 3D scene), the pose and
// points it returns, and the reasons it gives when the views cannot start a map.

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/geometry/two_view_geometry.h"
#include "test_support.h"
#include "two_view_scene.h"

namespace mavis {
namespace {

using testing::DirectionErrorDeg;
using ::testing::HasSubstr;
using testing::MakeGeneralScene;
using testing::MakePlanarScene;
using testing::RotationErrorDeg;
using testing::TwoViewScene;

TEST(EstimateTwoViewGeometry, ChoosesTheEssentialMatrixOnA3DScene) {
  Rng rng(/*seed=*/41);
  for (int trial = 0; trial < 5; ++trial) {
    const SE3d T_2_1(SO3d::Exp(rng.Gaussian3(0.05)), Eigen::Vector3d(0.5, 0.05, 0.1));
    TwoViewScene scene = MakeGeneralScene(rng, 300, T_2_1, 2.0, 10.0);
    const std::vector<char> outlier = testing::Corrupt(rng, &scene, 1.0, 0.3);
    TwoViewOptions options;
    options.ransac.seed = trial + 1;
    const TwoViewResult result = EstimateTwoViewGeometry(scene.x1, scene.x2, options);
    ASSERT_TRUE(result.success) << ToString(result.failure) << ": " << result.message;
    EXPECT_EQ(result.model, TwoViewModel::kEssential);
    EXPECT_LT(result.homography_ratio, 0.45);
    // Measured over these 5 trials: rotation 0.09-0.31 deg, direction 0.3-1.6 deg, median
    // relative point error 0.023-0.065 (depths up to 10 m on a 0.5 m baseline).
    EXPECT_LT(RotationErrorDeg(result.T_2_1.rotation(), T_2_1.rotation()), 0.5) << trial;
    EXPECT_LT(DirectionErrorDeg(result.T_2_1.translation(), T_2_1.translation()), 3.0) << trial;
    EXPECT_NEAR(result.T_2_1.translation().norm(), 1.0, 1e-12);
    EXPECT_GT(result.num_triangulated, 150);
    EXPECT_GT(result.median_parallax_deg, 1.0);
    // Triangulated points match the truth up to the unknown scale.
    const double scale = T_2_1.translation().norm();
    std::vector<double> rel;
    for (size_t i = 0; i < scene.X_1.size(); ++i) {
      if (!result.triangulated_mask[i]) continue;
      if (!outlier[i]) {
        rel.push_back((result.points_1[i] * scale - scene.X_1[i]).norm() / scene.X_1[i].norm());
      }
    }
    std::nth_element(rel.begin(), rel.begin() + rel.size() / 2, rel.end());
    EXPECT_LT(rel[rel.size() / 2], 0.1) << "median relative point error";
  }
}

TEST(EstimateTwoViewGeometry, ChoosesTheHomographyOnAPlane) {
  Rng rng(/*seed=*/42);
  const SE3d T_2_1(SO3d::Exp(Eigen::Vector3d(0.02, -0.05, 0.01)), Eigen::Vector3d(0.3, 0.0, 0.05));
  const Eigen::Vector3d n = Eigen::Vector3d(0.0, -0.5, 1.0).normalized();  // a tilted floor
  TwoViewScene scene = MakePlanarScene(rng, 300, T_2_1, n, 2.0);
  // ORB-SLAM's scores assume keypoint noise well below score_sigma_px: at 1 px in both images
  // the 1-dof epipolar residual outscores the 2-dof transfer error even on a plane.
  testing::Corrupt(rng, &scene, 0.5, 0.3);
  const TwoViewResult result = EstimateTwoViewGeometry(scene.x1, scene.x2, {});
  ASSERT_TRUE(result.success) << ToString(result.failure) << ": " << result.message;
  EXPECT_EQ(result.model, TwoViewModel::kHomography);
  EXPECT_GT(result.homography_ratio, 0.45);
  EXPECT_LT(RotationErrorDeg(result.T_2_1.rotation(), T_2_1.rotation()), 0.5);
  EXPECT_LT(DirectionErrorDeg(result.T_2_1.translation(), T_2_1.translation()), 3.0);
  EXPECT_GT(result.num_triangulated, 150);
}

TEST(EstimateTwoViewGeometry, ReportsPointsBehindTheCameras) {
  Rng rng(/*seed=*/47);
  const SE3d T_2_1(SO3d::Exp(Eigen::Vector3d(0.02, -0.03, 0.01)), Eigen::Vector3d(0.5, 0.0, 0.1));
  TwoViewScene scene = MakeGeneralScene(rng, 200, T_2_1);
  // 35 % of the points behind both cameras: they satisfy the epipolar constraint (it holds
  // for rays, not half-rays) but no decomposition puts them in front.
  for (size_t i = 0; i < scene.x1.size(); i += 3) {
    for (;;) {
      const Eigen::Vector3d ray((rng.Uniform(0, 640) - 320) / testing::kFocalPx,
                                (rng.Uniform(0, 480) - 240) / testing::kFocalPx, 1.0);
      const Eigen::Vector3d X1 = -ray * rng.Uniform(2.0, 8.0);
      const Eigen::Vector3d X2 = T_2_1 * X1;
      if (!testing::InImage(-X2)) continue;
      scene.x1[i] = X1.hnormalized();
      scene.x2[i] = X2.hnormalized();
      break;
    }
  }
  testing::Corrupt(rng, &scene, 0.5, 0.0);
  const TwoViewResult result = EstimateTwoViewGeometry(scene.x1, scene.x2, {});
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.failure, TwoViewFailure::kPointsBehind) << result.message;
  EXPECT_THAT(result.message, HasSubstr("behind a camera, at most 20 %"));
}

TEST(EstimateTwoViewGeometry, ReportsTooLittleParallaxWithTheNumbers) {
  Rng rng(/*seed=*/43);
  // A 1 cm baseline at 3-10 m: ~0.1 deg of parallax.
  const SE3d T_2_1(SO3d::Exp(Eigen::Vector3d(0.0, 0.1, 0.0)), Eigen::Vector3d(0.01, 0.0, 0.0));
  TwoViewScene scene = MakeGeneralScene(rng, 200, T_2_1, 3.0, 10.0);
  testing::Corrupt(rng, &scene, 0.5, 0.1);
  const TwoViewResult result = EstimateTwoViewGeometry(scene.x1, scene.x2, {});
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.failure, TwoViewFailure::kTooLittleParallax) << result.message;
  EXPECT_THAT(result.message, HasSubstr("parallax"));
  EXPECT_THAT(result.message, HasSubstr("< 1"));
  EXPECT_EQ(ToString(result.failure), "too little parallax");
}

TEST(EstimateTwoViewGeometry, PureRotationIsTooLittleParallax) {
  Rng rng(/*seed=*/44);
  const SE3d T_2_1(SO3d::Exp(Eigen::Vector3d(0.05, 0.1, -0.02)), Eigen::Vector3d::Zero());
  TwoViewScene scene = MakeGeneralScene(rng, 200, T_2_1);
  testing::Corrupt(rng, &scene, 0.5, 0.0);
  const TwoViewResult result = EstimateTwoViewGeometry(scene.x1, scene.x2, {});
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.model, TwoViewModel::kHomography);
  EXPECT_EQ(result.failure, TwoViewFailure::kTooLittleParallax) << result.message;
}

TEST(EstimateTwoViewGeometry, ReportsTooFewAndInvalidInput) {
  Rng rng(/*seed=*/45);
  TwoViewScene scene = MakeGeneralScene(rng, 30, testing::RandomSmallMotion(rng, 0.5));
  const TwoViewResult few = EstimateTwoViewGeometry(scene.x1, scene.x2, {});
  EXPECT_EQ(few.failure, TwoViewFailure::kTooFewCorrespondences);
  EXPECT_THAT(few.message, HasSubstr("30 correspondences, need 50"));
  EXPECT_EQ(few.inlier_mask.size(), 30u);
  scene = MakeGeneralScene(rng, 100, testing::RandomSmallMotion(rng, 0.5));
  scene.x1[17].y() = std::numeric_limits<double>::quiet_NaN();
  const TwoViewResult nan = EstimateTwoViewGeometry(scene.x1, scene.x2, {});
  EXPECT_EQ(nan.failure, TwoViewFailure::kInvalidInput);
  EXPECT_THAT(nan.message, HasSubstr("correspondence 17"));
  // Pure noise: no model keeps 50 inliers.
  std::vector<Eigen::Vector2d> a, b;
  for (int i = 0; i < 100; ++i) {
    a.emplace_back(rng.Uniform(-0.6, 0.6), rng.Uniform(-0.5, 0.5));
    b.emplace_back(rng.Uniform(-0.6, 0.6), rng.Uniform(-0.5, 0.5));
  }
  const TwoViewResult noise = EstimateTwoViewGeometry(a, b, {});
  EXPECT_FALSE(noise.success);
  EXPECT_EQ(noise.failure, TwoViewFailure::kTooFewInliers) << noise.message;
  EXPECT_THAT(noise.message, HasSubstr("need 50"));
  EXPECT_THAT([] { TwoViewOptions{.homography_ratio = 1.5}.Check(); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("homography_ratio")));
}

TEST(EstimateTwoViewGeometry, IsDeterministicForASeed) {
  Rng rng(/*seed=*/46);
  TwoViewScene scene = MakeGeneralScene(rng, 200, testing::RandomSmallMotion(rng, 0.5));
  testing::Corrupt(rng, &scene, 1.0, 0.3);
  const TwoViewResult a = EstimateTwoViewGeometry(scene.x1, scene.x2, {});
  const TwoViewResult b = EstimateTwoViewGeometry(scene.x1, scene.x2, {});
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.T_2_1.matrix(), b.T_2_1.matrix());
  EXPECT_EQ(a.inlier_mask, b.inlier_mask);
  EXPECT_EQ(a.triangulated_mask, b.triangulated_mask);
}

}  // namespace
}  // namespace mavis
