#include "mavis/recon/incremental_sfm.h"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/recon/sfm_evaluation.h"
#include "synthetic_scene.h"
#include "test_support.h"

namespace mavis::recon {
namespace {

std::vector<GroundTruthCamera> Truth(const testing::SyntheticScene& scene) {
  std::vector<GroundTruthCamera> truth;
  const SparseCamera& c = scene.problem.cameras[0];
  for (std::size_t i = 0; i < scene.T_cam_world.size(); ++i) {
    GroundTruthCamera g;
    g.name = scene.problem.images[i].name;
    g.T_cam_world = scene.T_cam_world[i];
    g.K << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
    truth.push_back(g);
  }
  return truth;
}

TEST(IncrementalSfm, RecoversThePosesOfASyntheticScene) {
  testing::SyntheticSceneOptions so;
  so.num_images = 10;
  so.outlier_ratio = 0.05;
  const testing::SyntheticScene scene = testing::MakeSyntheticScene(so);
  int calls = 0;
  const SfmResult result = RunIncrementalSfm(scene.problem, {}, [&calls](int, int) { ++calls; });
  ASSERT_TRUE(result.report.success) << result.report.message;
  EXPECT_EQ(result.report.num_registered, 10);
  EXPECT_GT(calls, 0);
  EXPECT_GT(result.report.num_points, 400);
  EXPECT_LT(result.report.mean_reprojection_error_px, 0.5);  // noise 0.3 px
  const SfmAccuracy accuracy = EvaluateSfm(result.model, Truth(scene));
  ASSERT_TRUE(accuracy.ok) << accuracy.message;
  EXPECT_EQ(accuracy.num_compared, 10);
  EXPECT_LT(accuracy.max_center_error, 0.01);  // m, cameras 6 m from the scene
  EXPECT_LT(accuracy.max_rotation_error_deg, 0.05);
  EXPECT_LT(accuracy.mean_truth_reprojection_px, 0.6);
  // Each model point carries its track, consistent with the images' 2D points.
  for (const SparsePoint& p : result.model.points) {
    ASSERT_GE(p.track.size(), 2u);
    for (const TrackElement& e : p.track) {
      EXPECT_EQ(result.model.FindImage(e.image_id)->observations[e.observation_index].point_id,
                p.id);
    }
  }
}

TEST(IncrementalSfm, SameInputSameModel) {
  testing::SyntheticSceneOptions so;
  so.num_images = 6;
  const testing::SyntheticScene scene = testing::MakeSyntheticScene(so);
  const SfmResult a = RunIncrementalSfm(scene.problem, {});
  const SfmResult b = RunIncrementalSfm(scene.problem, {});
  ASSERT_EQ(a.model.points.size(), b.model.points.size());
  for (std::size_t i = 0; i < a.model.images.size(); ++i) {
    // Ceres' multi-threaded Schur complement sums in varying order: equal to rounding.
    EXPECT_THAT(a.model.images[i].T_cam_world,
                mavis::testing::PoseNear(b.model.images[i].T_cam_world, 1e-9));
  }
}

TEST(IncrementalSfm, ReportsImagesWithoutOverlap) {
  testing::SyntheticSceneOptions so;
  so.num_images = 4;
  testing::SyntheticScene scene = testing::MakeSyntheticScene(so);
  scene.problem.pairs.clear();
  const SfmResult result = RunIncrementalSfm(scene.problem, {});
  EXPECT_FALSE(result.report.success);
  EXPECT_THAT(result.report.message, ::testing::HasSubstr("do not overlap"));
  EXPECT_EQ(result.report.num_registered, 0);
}

TEST(IncrementalSfm, NamesTheImageThatCannotRegister) {
  testing::SyntheticSceneOptions so;
  so.num_images = 6;
  testing::SyntheticScene scene = testing::MakeSyntheticScene(so);
  // Image 5 keeps its keypoints but loses every match.
  std::erase_if(scene.problem.pairs,
                [](const ImagePairMatches& p) { return p.image1 == 5 || p.image2 == 5; });
  const SfmResult result = RunIncrementalSfm(scene.problem, {});
  ASSERT_TRUE(result.report.success) << result.report.message;
  EXPECT_EQ(result.report.num_registered, 5);
  ASSERT_EQ(result.report.unregistered.size(), 1u);
  EXPECT_THAT(result.report.unregistered[0], ::testing::HasSubstr("image5.png"));
  EXPECT_FALSE(result.model.images[5].registered);
}

// Descriptors for the synthetic keypoints: every point has a random unit descriptor, seen with
// noise in each image (sigma `noise` per component before normalisation); clutter is random.
void AddDescriptors(testing::SyntheticScene* scene, double noise, std::uint64_t seed,
                    bool unrelated = false) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  const auto normalise = [](cv::Mat row) { cv::normalize(row, row); };
  cv::Mat point_descriptors(static_cast<int>(scene->points_world.size()), 128, CV_32F);
  for (int r = 0; r < point_descriptors.rows; ++r) {
    for (int k = 0; k < 128; ++k) point_descriptors.at<float>(r, k) = std::abs(gauss(rng));
    normalise(point_descriptors.row(r));
  }
  for (std::size_t i = 0; i < scene->problem.images.size(); ++i) {
    SfmImage& image = scene->problem.images[i];
    image.descriptors.create(static_cast<int>(image.uv_px.size()), 128, CV_32F);
    for (int f = 0; f < image.descriptors.rows; ++f) {
      const int point = scene->point_of_feature[i][f];
      for (int k = 0; k < 128; ++k) {
        const float base = point >= 0 && !unrelated ? point_descriptors.at<float>(point, k)
                                                    : std::abs(gauss(rng)) / 11.3f;
        image.descriptors.at<float>(f, k) =
            std::max(0.0f, base + static_cast<float>(noise) * gauss(rng));
      }
      normalise(image.descriptors.row(f));
    }
  }
}

// An image without a single verified match registers by matching its descriptors against the
// model's points (SfmOptions::active_search); with descriptors unrelated to the points it must
// stay out (the ratio test and the PnP minimum reject chance matches).
TEST(IncrementalSfm, RegistersAnImageWithoutMatchesByItsDescriptors) {
  testing::SyntheticSceneOptions so;
  so.num_images = 6;
  testing::SyntheticScene scene = testing::MakeSyntheticScene(so);
  std::erase_if(scene.problem.pairs,
                [](const ImagePairMatches& p) { return p.image1 == 5 || p.image2 == 5; });
  AddDescriptors(&scene, 0.02, 7);
  const SfmResult result = RunIncrementalSfm(scene.problem, {});
  ASSERT_TRUE(result.report.success) << result.report.message;
  EXPECT_EQ(result.report.num_registered, 6);
  EXPECT_TRUE(result.model.images[5].registered);
  const SfmAccuracy accuracy = EvaluateSfm(result.model, Truth(scene));
  ASSERT_TRUE(accuracy.ok) << accuracy.message;
  EXPECT_LT(accuracy.max_center_error, 0.01);
  EXPECT_LT(accuracy.max_rotation_error_deg, 0.05);

  SfmOptions off;
  off.active_search = false;
  EXPECT_EQ(RunIncrementalSfm(scene.problem, off).report.num_registered, 5);

  AddDescriptors(&scene, 0.02, 7, /*unrelated=*/true);
  const SfmResult unrelated = RunIncrementalSfm(scene.problem, {});
  EXPECT_EQ(unrelated.report.num_registered, 5);
  EXPECT_FALSE(unrelated.model.images[5].registered);
}

// With a PnP minimum no image can reach, every image after the initial pair must come in through
// the two-view registration (relative pose to a registered neighbour, scale from the model
// points it sees), and the poses must still agree with the truth after bundle adjustment.
TEST(IncrementalSfm, RegistersFromTwoViewGeometryWhenPnpCannot) {
  testing::SyntheticSceneOptions so;
  so.num_images = 8;
  so.outlier_ratio = 0.05;
  const testing::SyntheticScene scene = testing::MakeSyntheticScene(so);
  SfmOptions options;
  options.min_pnp_inliers = 100000;
  const SfmResult result = RunIncrementalSfm(scene.problem, options);
  ASSERT_TRUE(result.report.success) << result.report.message;
  EXPECT_EQ(result.report.num_registered, 8);
  EXPECT_LT(result.report.mean_reprojection_error_px, 0.5);
  const SfmAccuracy accuracy = EvaluateSfm(result.model, Truth(scene));
  ASSERT_TRUE(accuracy.ok) << accuracy.message;
  EXPECT_LT(accuracy.max_center_error, 0.01);
  EXPECT_LT(accuracy.max_rotation_error_deg, 0.1);  // measured 0.059 (PnP path: < 0.05)

  // Without it (and without second models) only the initial pair registers, and the others say
  // why.
  options.two_view_registration = false;
  options.max_merged_models = 0;
  const SfmResult pnp_only = RunIncrementalSfm(scene.problem, options);
  EXPECT_EQ(pnp_only.report.num_registered, 2);
  EXPECT_EQ(pnp_only.report.unregistered.size(), 6u);
}

// With neither PnP nor the two-view registration able to add an image, every image must come in
// through second models started from pairs of the unregistered images and merged by the
// similarity their seam pairs (verified pairs across the models) give.
TEST(IncrementalSfm, MergesSecondModelsWhenNoImageCanRegister) {
  testing::SyntheticSceneOptions so;
  so.num_images = 8;
  so.outlier_ratio = 0.05;
  const testing::SyntheticScene scene = testing::MakeSyntheticScene(so);
  SfmOptions options;
  options.min_pnp_inliers = 100000;
  options.two_view_registration = false;
  options.max_merged_models = 4;
  const SfmResult result = RunIncrementalSfm(scene.problem, options);
  ASSERT_TRUE(result.report.success) << result.report.message;
  EXPECT_EQ(result.report.num_registered, 8);
  EXPECT_GE(result.report.num_merged_models, 1);
  EXPECT_LE(result.report.num_merged_models, 4);
  EXPECT_LT(result.report.mean_reprojection_error_px, 0.5);
  const SfmAccuracy accuracy = EvaluateSfm(result.model, Truth(scene));
  ASSERT_TRUE(accuracy.ok) << accuracy.message;
  EXPECT_LT(accuracy.max_center_error, 0.01);
  EXPECT_LT(accuracy.max_rotation_error_deg, 0.1);
}

}  // namespace
}  // namespace mavis::recon
