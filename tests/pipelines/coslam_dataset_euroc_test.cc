// EuRoC V1_01 micro's stereo pair as two cameras mapping together (issue 9, real data): cam0
// and cam1 of mav0 start at their calibrated mounts (the sample has no ground truth), so the map
// is metric from the first step; the estimated distance between the two camera centres must stay
// at the calibrated baseline (11 cm) and their relative rotation at the calibrated one, step
// after step, and the points they triangulate must lie in front of both at the depths of the
// Vicon room. Skips without the shared data.

#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "mavis/pipelines/coslam_dataset.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

namespace fs = std::filesystem;

TEST(CoSlamDatasetEuroc, StereoPairMapsTogetherAtTheCalibratedBaseline) {
  const fs::path dir = testing::SharedDataDir() / "euroc_v1_01_micro";
  if (!fs::exists(dir)) GTEST_SKIP() << "no EuRoC sample at " << dir;
  CoSlamDatasetOptions options;
  options.cameras = ParseCoSlamCameras("mav0/cam0,mav0/cam1");
  const CoSlamDatasetResult r = RunCoSlamOnDataset(dir, options);
  std::printf("%s", FormatCoSlamDatasetSummary(r).c_str());
  const CoSlamDatasetMetrics& m = r.metrics;

  // 95 stereo frames, cam1's four trailing rows without images are not steps.
  EXPECT_GE(m.num_steps, 90);
  ASSERT_TRUE(m.initialised) << m.init_reason;
  EXPECT_TRUE(m.metric_map);
  EXPECT_LE(m.init_s, 0.5);
  ASSERT_EQ(m.cameras.size(), 2u);
  for (const CoSlamCameraMetrics& c : m.cameras) {
    EXPECT_GE(c.num_pose_steps, m.num_steps * 9 / 10) << c.label << ": " << c.last_reason;
    EXPECT_LT(c.mean_reprojection_rms_px, 1.5) << c.label;
  }

  ASSERT_EQ(m.rig_pairs.size(), 1u);
  const RigPairMetrics& rig = m.rig_pairs[0];
  EXPECT_NEAR(rig.calibrated_m, 0.110, 0.002);
  EXPECT_GE(rig.num_steps, m.num_steps * 9 / 10);
  EXPECT_DOUBLE_EQ(rig.scale, 1.0);  // metric: no scale fitted
  // Within 1 cm (9 %) over every step, and half of that in RMS.
  EXPECT_LT(rig.rms_error_m, 0.005);
  EXPECT_LT(rig.max_abs_error_m, 0.010);
  EXPECT_LT(rig.relative_rotation_rms_deg, 0.5);

  EXPECT_GE(m.final_static, 60);  // 92 measured: the MAV hardly moves, few new points
  ASSERT_FALSE(m.depths.empty());
  for (const DepthStats& d : m.depths) {
    // The Vicon room is about 8 m across; the sample looks at its far wall and floor.
    EXPECT_LE(d.num_behind, d.num_points / 100) << "camera " << d.camera;
    EXPECT_GT(d.median_m, 1.0) << "camera " << d.camera;
    EXPECT_LT(d.median_m, 8.0) << "camera " << d.camera;
  }
}

}  // namespace
}  // namespace mavis::pipelines
