// PnP: P3P exact on noise-free data (every root consistent, one the truth), PnP-RANSAC with
// outliers and noise, determinism and bad input.

#include <array>
#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/geometry/pnp.h"
#include "test_support.h"
#include "two_view_scene.h"

namespace mavis {
namespace {

using ::testing::HasSubstr;
using testing::kFocalPx;

struct PnpScene {
  SE3d T_cam_world;
  std::vector<Eigen::Vector2d> x;
  std::vector<Eigen::Vector3d> X_world;
};

PnpScene MakePnpScene(Rng& rng, int n) {
  PnpScene s;
  s.T_cam_world = testing::RandomPose(rng, 3.0);
  const SE3d T_world_cam = s.T_cam_world.inverse();
  while (static_cast<int>(s.x.size()) < n) {
    const Eigen::Vector3d ray((rng.Uniform(0, 640) - 320) / kFocalPx,
                              (rng.Uniform(0, 480) - 240) / kFocalPx, 1.0);
    const Eigen::Vector3d X_cam = ray * rng.Uniform(2.0, 10.0);
    s.x.push_back(X_cam.hnormalized());
    s.X_world.push_back(T_world_cam * X_cam);
  }
  return s;
}

TEST(SolveP3P, IsExactOnNoiseFreeData) {
  Rng rng(/*seed=*/51);
  int total = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const PnpScene s = MakePnpScene(rng, 3);
    std::array<Eigen::Vector3d, 3> bearings, points;
    for (int i = 0; i < 3; ++i) {
      bearings[i] = trial % 2 ? s.x[i].homogeneous() : s.x[i].homogeneous().normalized();
      points[i] = s.X_world[i];
    }
    const std::vector<SE3d> poses = SolveP3P(bearings, points);
    ASSERT_FALSE(poses.empty()) << trial;
    ASSERT_LE(poses.size(), 4u);
    total += static_cast<int>(poses.size());
    double best = std::numeric_limits<double>::infinity();
    for (const SE3d& T : poses) {
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d p = T * points[i];
        EXPECT_GT(p.z(), 0.0);
        EXPECT_LT((p.hnormalized() - s.x[i]).norm(), 1e-9) << trial;
      }
      best = std::min(best, (T.inverse() * s.T_cam_world).Log().norm());
    }
    EXPECT_LT(best, 1e-8) << trial;
  }
  EXPECT_GT(total, 500);
}

TEST(SolveP3P, CollinearOrNonFinitePointsGiveNoPose) {
  const std::array<Eigen::Vector3d, 3> bearings = {
      Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.1, 0, 1), Eigen::Vector3d(0.2, 0, 1)};
  EXPECT_TRUE(SolveP3P(bearings, {Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(1, 0, 5),
                                  Eigen::Vector3d(2, 0, 5)})
                  .empty());
  EXPECT_TRUE(SolveP3P(bearings, {Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(1, 0, 5),
                                  Eigen::Vector3d(0, std::nan(""), 5)})
                  .empty());
}

TEST(EstimatePnp, RecoversThePoseWith40PercentOutliersAt1Px) {
  Rng rng(/*seed=*/52);
  for (int trial = 0; trial < 10; ++trial) {
    PnpScene s = MakePnpScene(rng, 300);
    std::vector<char> outlier(s.x.size(), 0);
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (rng.Uniform() < 0.4) {
        outlier[i] = 1;
        s.x[i] = Eigen::Vector2d((rng.Uniform(0, 640) - 320) / kFocalPx,
                                 (rng.Uniform(0, 480) - 240) / kFocalPx);
      } else {
        s.x[i] += Eigen::Vector2d(rng.Gaussian(), rng.Gaussian()) / kFocalPx;
      }
    }
    PnpOptions options;
    options.ransac.seed = trial + 1;
    const PnpResult result = EstimatePnp(s.x, s.X_world, options);
    ASSERT_TRUE(result.success) << result.message;
    int kept_in = 0, kept_out = 0, num_in = 0;
    for (size_t i = 0; i < s.x.size(); ++i) {
      num_in += !outlier[i];
      if (result.inlier_mask[i]) (outlier[i] ? kept_out : kept_in)++;
    }
    EXPECT_GE(kept_in, 0.98 * num_in);  // 4 px at 1 px noise
    EXPECT_LE(kept_out, 3);
    const SE3d error = result.T_cam_world * s.T_cam_world.inverse();
    EXPECT_LT(error.rotation().angle() * 180.0 / M_PI, 0.2) << trial;
    EXPECT_LT(
        (result.T_cam_world.inverse().translation() - s.T_cam_world.inverse().translation()).norm(),
        0.05)
        << trial;
    EXPECT_NEAR(result.rms_error_px, std::sqrt(2.0), 0.3);  // 2D noise of 1 px per axis
  }
}

TEST(EstimatePnp, IsDeterministicForASeed) {
  Rng rng(/*seed=*/53);
  PnpScene s = MakePnpScene(rng, 100);
  for (int i = 0; i < 30; ++i) s.x[i] += Eigen::Vector2d(0.05, -0.04);
  const PnpResult a = EstimatePnp(s.x, s.X_world, {});
  const PnpResult b = EstimatePnp(s.x, s.X_world, {});
  ASSERT_TRUE(a.success);
  EXPECT_EQ(a.T_cam_world.matrix(), b.T_cam_world.matrix());
  EXPECT_EQ(a.inlier_mask, b.inlier_mask);
  EXPECT_EQ(a.num_iterations, b.num_iterations);
}

TEST(EstimatePnp, ReportsBadInput) {
  Rng rng(/*seed=*/54);
  PnpScene s = MakePnpScene(rng, 20);
  const PnpResult few = EstimatePnp(std::span(s.x).first(3), std::span(s.X_world).first(3), {});
  EXPECT_FALSE(few.success);
  EXPECT_THAT(few.message, HasSubstr("3 correspondences, need 4"));
  s.X_world[5].z() = std::numeric_limits<double>::quiet_NaN();
  const PnpResult nan = EstimatePnp(s.x, s.X_world, {});
  EXPECT_FALSE(nan.success);
  EXPECT_THAT(nan.message, HasSubstr("correspondence 5 is not finite"));
  s = MakePnpScene(rng, 8);
  const PnpResult too_few_inliers = EstimatePnp(s.x, s.X_world, {});
  EXPECT_FALSE(too_few_inliers.success);
  EXPECT_THAT(too_few_inliers.message, HasSubstr("need 12"));
  EXPECT_THAT([] { PnpOptions{.max_error_px = 0.0}.Check(); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("max_error_px")));
}

}  // namespace
}  // namespace mavis
