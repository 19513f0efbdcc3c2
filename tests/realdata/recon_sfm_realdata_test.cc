// SfM on real images with ground-truth cameras: every view registers, and after a Sim3 alignment
// of the camera centres the poses agree with the truth; the model's points, reprojected with the
// given calibration, land on their keypoints. Images are downscaled to keep each case under a
// minute on two cores; the thresholds hold the measured values (docs/recon.md) with a margin.

#include <iostream>

#include <gtest/gtest.h>

#include "mavis/pipelines/recon_run.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

namespace fs = std::filesystem;

struct Expectation {
  const char* dataset;
  int max_size_px;
  int num_images;
  double max_mean_center_error;  // ground-truth units
  double max_mean_rotation_deg;
  double max_truth_reprojection_px;
};

ReconRunResult Run(const fs::path& dir, int max_size_px) {
  ReconRunOptions options;
  options.dense = false;
  options.input.max_size_px = max_size_px;
  return RunRecon(dir, options);
}

void Check(const Expectation& e) {
  const fs::path dir = mavis::testing::SharedDataDir() / e.dataset;
  if (!fs::exists(dir)) GTEST_SKIP() << "no dataset at " << dir;
  const ReconRunResult result = Run(dir, e.max_size_px);
  EXPECT_EQ(result.num_images, e.num_images);
  EXPECT_EQ(result.sfm.num_registered, e.num_images);
  EXPECT_LT(result.sfm.mean_reprojection_error_px, 1.0);
  ASSERT_TRUE(result.accuracy.has_value());
  ASSERT_TRUE(result.accuracy->ok) << result.accuracy->message;
  const recon::SfmAccuracy& a = *result.accuracy;
  EXPECT_EQ(a.num_compared, e.num_images);
  EXPECT_LT(a.mean_center_error, e.max_mean_center_error);
  EXPECT_LT(a.mean_rotation_error_deg, e.max_mean_rotation_deg);
  EXPECT_LT(a.mean_truth_reprojection_px, e.max_truth_reprojection_px);
  ::testing::Test::RecordProperty("mean_center_error", std::to_string(a.mean_center_error));
  ::testing::Test::RecordProperty("mean_rotation_error_deg",
                                  std::to_string(a.mean_rotation_error_deg));
  std::cout << e.dataset << ": " << result.sfm.num_registered << "/" << result.num_images
            << " registered, " << result.sfm.num_points << " points, reprojection "
            << result.sfm.mean_reprojection_error_px << " px; centre error " << a.mean_center_error
            << " mean / " << a.max_center_error << " max; rotation " << a.mean_rotation_error_deg
            << " deg mean; with the true cameras " << a.mean_truth_reprojection_px << " px\n";
}

// Measured at 1024 px: centre 3.4 mm mean / 5.5 mm max, rotation 0.035 deg mean / 0.059 max,
// 0.39 px reprojection with the LIDAR cameras.
TEST(ReconRealData, FountainP11MatchesTheLidarCameras) {
  Check({"strecha_fountain_p11", 1024, 11, 0.01, 0.1, 1.0});
}

// Measured: 47/47, centre 1.5 mm mean (the object is ~16 cm across), rotation 0.23 deg mean,
// 4.5 px reprojection with the given P matrices (intrinsics held at the given K).
TEST(ReconRealData, TempleRingRegistersAllViews) {
  Check({"middlebury_templeRing", 0, 47, 0.004, 0.5, 8.0});
}

// 16 views 22.5 deg apart: most tracks span two views, so most views register from the two-view
// geometry with a registered neighbour (SfmOptions::two_view_registration). Measured: 16/16,
// centre 2.5 mm mean / 6.9 mm max, rotation 0.29 deg mean, 1.06 px with the given P matrices.
TEST(ReconRealData, TempleSparseRingRegistersAllViews) {
  Check({"middlebury_templeSparseRing", 0, 16, 0.004, 0.5, 2.0});
}

// Two weak links of the ring (dinoSR0005-0006-0007 with 19 and 16 verified matches,
// 0012-0013-0014 with 31 and 19) leave the views between them with 0-2 model points through
// their tracks, and the pair geometry of 0005-0006 is degenerate; the views come in by 2D-3D
// matching of their descriptors against the model's points (SfmOptions::active_search, 0006:
// 9 RANSAC inliers, confirmed by the search by projection). Measured: 16/16, centre 3.7 mm
// mean / 7.6 mm max, rotation 0.45 deg mean / 0.76 max, 16 px with the given P matrices (the
// focal length is 3310 px, so 0.3 deg is ~17 px); other seeds and ratios: 3.5-5.6 mm,
// 0.38-0.76 deg, 13-26 px.
TEST(ReconRealData, DinoSparseRingRegistersAllViews) {
  Check({"middlebury_dinoSparseRing", 0, 16, 0.007, 0.9, 30.0});
}

}  // namespace
}  // namespace mavis::pipelines
