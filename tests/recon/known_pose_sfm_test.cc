#include <gtest/gtest.h>

#include "mavis/base/rng.h"
#include "mavis/recon/incremental_sfm.h"
#include "synthetic_scene.h"

namespace mavis::recon {
namespace {

TEST(KnownPoseSfm, TriangulatesInTheFrameOfThePriors) {
  testing::SyntheticSceneOptions so;
  so.num_images = 8;
  const testing::SyntheticScene scene = testing::MakeSyntheticScene(so);
  // Vehicle poses with 2 cm / 0.2 deg errors, one image without a pose.
  Rng rng(9);
  std::vector<std::optional<SE3d>> priors;
  for (int i = 0; i < so.num_images; ++i) {
    const SE3d noise(SO3d::Exp(rng.Gaussian3(0.2 * 3.14159 / 180.0)), rng.Gaussian3(0.02));
    priors.push_back(noise * scene.T_cam_world[i]);
  }
  priors[3].reset();
  SfmOptions options;
  options.prior_sigma_position_m = 0.02;
  options.prior_sigma_rotation_deg = 0.2;
  const SfmResult result = RunKnownPoseSfm(scene.problem, priors, options);
  ASSERT_TRUE(result.report.success) << result.report.message;
  EXPECT_EQ(result.report.num_registered, so.num_images);
  // No alignment: the model is metric and in the world frame of the priors.
  double max_center_error = 0.0;
  for (int i = 0; i < so.num_images; ++i) {
    const Eigen::Vector3d c = result.model.images[i].T_cam_world.inverse().translation();
    const Eigen::Vector3d c_true = scene.T_cam_world[i].inverse().translation();
    max_center_error = std::max(max_center_error, (c - c_true).norm());
  }
  // The priors are off by up to 7 cm; the images pull the poses to 1.2 cm (measured).
  EXPECT_LT(max_center_error, 0.03);
  // Points land near their true position (structure is 1.5 m across, 6 m away).
  double sum = 0.0;
  int count = 0;
  for (const SparsePoint& p : result.model.points) {
    const SparseImage& image = result.model.images[p.track[0].image_id - 1];
    const int truth = scene.point_of_feature[image.id - 1][p.track[0].observation_index];
    if (truth < 0) continue;
    sum += (p.point_world - scene.points_world[truth]).norm();
    ++count;
  }
  ASSERT_GT(count, 300);
  EXPECT_LT(sum / count, 0.03);
}

}  // namespace
}  // namespace mavis::recon
