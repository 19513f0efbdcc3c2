// The monocular SLAM on real images (thesis ch. 4 targets):
//  - KITTI odometry 07, frames 0-159 (1226x370 at 10 Hz, a car driving 90.6 m with two ~90 deg
//    turns): tracked from start to end, ATE <= 1.5 % of the path after Sim(3) alignment; RPE
//    over 1 s reported.
//  - EuRoC V1_01 micro (4.7 s, the MAV nearly still): no map, and the system says why; no
//    trajectory is made up.

#include <filesystem>
#include <iostream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/pipelines/slam_run.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

namespace fs = std::filesystem;

// Forward driving: the initialisation must not wait for sideways parallax (it starts within the
// first second, frame 9 with the code of this commit), and the two turns must not lose the map.
TEST(SlamRealData, Kitti07ClipTrackedStartToEndWithinOneAndAHalfPercent) {
  const fs::path dir = testing::SharedDataDir() / "kitti_odometry_07_clip";
  if (!fs::exists(dir)) GTEST_SKIP() << "no KITTI clip at " << dir;
  SlamRunOptions options;
  options.slam.mapping_thread = false;
  const SlamRunResult r = RunSlamOnDataset(dir, options);
  std::cout << FormatSlamSummary(r);
  const SlamRunMetrics& m = r.metrics;
  EXPECT_EQ(m.num_frames, 160);
  ASSERT_TRUE(m.has_ground_truth);
  EXPECT_NEAR(m.path_length_m, 90.6, 0.5);
  ASSERT_TRUE(m.initialised) << m.last_reason;
  EXPECT_LE(m.init_after_motion_s, 2.0);
  EXPECT_TRUE(m.tracked_to_end) << r.frames.back().reason;
  EXPECT_EQ(m.num_lost_frames, 0);
  ASSERT_TRUE(m.frames.ok) << m.frames.reason;
  std::cout << "KITTI 07 clip: ATE " << m.frames.ate_rmse_m << " m (" << m.frames.ate_percent
            << " % of the " << m.frames.path_length_m << " m tracked), RPE(1 s) "
            << m.frames.rpe_translation_rmse_m << " m / " << m.frames.rpe_rotation_rmse_deg
            << " deg, keyframe ATE " << m.keyframes.ate_rmse_m << " m\n";
  // Frames before the initialisation have no pose; the rest of the clip must.
  EXPECT_GE(m.num_pose_frames, 150);
  EXPECT_LE(m.frames.ate_percent, 1.5);
}

TEST(SlamRealData, EurocMicroSampleSaysWhyItCannotInitialise) {
  const fs::path dir = testing::SharedDataDir() / "euroc_v1_01_micro";
  if (!fs::exists(dir)) GTEST_SKIP() << "no EuRoC sample at " << dir;
  SlamRunOptions options;
  options.slam.mapping_thread = false;
  const SlamRunResult r = RunSlamOnDataset(dir, options);
  std::cout << FormatSlamSummary(r);
  const SlamRunMetrics& m = r.metrics;
  EXPECT_GT(m.num_frames, 90);
  EXPECT_FALSE(m.initialised);
  EXPECT_EQ(m.num_pose_frames, 0);
  EXPECT_TRUE(r.frame_trajectory.empty());
  EXPECT_TRUE(r.keyframe_trajectory.empty());
  EXPECT_TRUE(r.map_points.empty());
  EXPECT_EQ(m.states.at("INITIALISING"), m.num_frames);
  // Every frame says what the initialisation waits for.
  for (const slam::FrameResult& f : r.frames) EXPECT_FALSE(f.reason.empty());
  EXPECT_THAT(m.last_reason,
              ::testing::AnyOf(::testing::HasSubstr("parallax"), ::testing::HasSubstr("motion"),
                               ::testing::HasSubstr("inlier")));
  // The metrics say so instead of reporting errors of a trajectory that is not there.
  EXPECT_FALSE(m.frames.ok);
}

}  // namespace
}  // namespace mavis::pipelines
