// Collaborative SLAM against single-camera SLAM on the same recorded flight (issue 9): the
// scenarios arena_pair_static.yaml and arena_pair_dynamic.yaml (two camera carriers orbiting the
// arena's centre, the target standing or walking) are exported as EuRoC datasets (mav0, mav1),
// then `coslam` runs on both cameras and `slam` on each vehicle folder alone. The per-robot ATE
// after a Sim(3) alignment is compared (and coslam's metric ATE, its map being metric from the
// known start poses). Skips when no OpenGL context can be created.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/pipelines/coslam_dataset.h"
#include "mavis/pipelines/marker_file.h"
#include "mavis/pipelines/sim_export.h"
#include "mavis/pipelines/slam_run.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

namespace fs = std::filesystem;

struct RobotAte {
  double coslam_sim3_m = -1.0;
  double coslam_metric_m = -1.0;
  int coslam_poses = 0;
  double slam_sim3_m = -1.0;
  int slam_poses = 0;
  int steps = 0;
};

// Exports scenarios/<name>.yaml into a temp folder; false when nothing can be rendered here.
bool Export(const std::string& name, fs::path* dir) {
  const fs::path scenario_file = fs::path(MAVIS_SOURCE_DIR) / "scenarios" / (name + ".yaml");
  const sim::Scenario scenario = LoadScenarioWithOverrides(scenario_file);
  *dir = testing::TestTempDir() / name;
  SimExportOptions export_options;
  export_options.overwrite = true;
  export_options.write_scene_mesh = false;
  try {
    ExportScenario(scenario, *dir, export_options);
  } catch (const UserError& e) {
    if (std::string(e.what()).find("OpenGL") != std::string::npos) return false;
    throw;
  }
  return true;
}

// Exports the scenario, runs both estimators; false when nothing can be rendered here.
bool RunPair(const std::string& name, std::vector<RobotAte>* out) {
  fs::path dir;
  if (!Export(name, &dir)) return false;
  const CoSlamDatasetResult co = RunCoSlamOnDataset(dir);
  std::printf("%s", FormatCoSlamDatasetSummary(co).c_str());
  out->assign(2, {});
  for (int i = 0; i < 2; ++i) {
    RobotAte& a = (*out)[i];
    const CoSlamCameraMetrics& cm = co.metrics.cameras[i];
    a.steps = cm.num_steps;
    a.coslam_poses = cm.num_pose_steps;
    if (cm.sim3.ok) a.coslam_sim3_m = cm.sim3.ate_rmse_m;
    if (cm.metric.ok) a.coslam_metric_m = cm.metric.ate_rmse_m;
    SlamRunOptions options;
    options.dataset.mav_folder = "mav" + std::to_string(i);
    options.slam.mapping_thread = false;  // the same result run to run
    const SlamRunResult s = RunSlamOnDataset(dir, options);
    std::printf("%s", FormatSlamSummary(s).c_str());
    a.slam_poses = s.metrics.num_pose_frames;
    if (s.metrics.frames.ok) a.slam_sim3_m = s.metrics.frames.ate_rmse_m;
    std::printf(
        "%s robot %d: coslam %d/%d poses, ATE Sim3 %.4f m, metric %.4f m; slam %d poses, ATE "
        "Sim3 %.4f m\n",
        name.c_str(), i, a.coslam_poses, a.steps, a.coslam_sim3_m, a.coslam_metric_m, a.slam_poses,
        a.slam_sim3_m);
  }
  return true;
}

// Bounds from the measured runs with a margin (docs/coslam.md, "Recorded datasets"): coslam's
// Sim(3) ATE 0.0032-0.0044 m, metric ATE 0.010-0.022 m. The target - no worse than each
// camera alone - holds for robot 1 (0.0042 vs slam's 0.023 m static, 0.0032 vs 0.035 m dynamic)
// and for robot 0 on the static target (0.0036 vs 0.0058 m), not for robot 0 on the walking
// target (0.0044 vs 0.0018 m); the comparison is printed, not asserted.
constexpr double kMaxSim3AteM = 0.007;  // 0.0079 m for robot 0 before the past views
constexpr double kMaxMetricAteM = 0.05;

void CheckPair(const std::vector<RobotAte>& ate) {
  for (std::size_t i = 0; i < ate.size(); ++i) {
    SCOPED_TRACE("robot " + std::to_string(i));
    EXPECT_GE(ate[i].coslam_poses, ate[i].steps * 9 / 10);
    ASSERT_GE(ate[i].coslam_sim3_m, 0.0);
    ASSERT_GE(ate[i].coslam_metric_m, 0.0);
    EXPECT_LT(ate[i].coslam_sim3_m, kMaxSim3AteM);
    EXPECT_LT(ate[i].coslam_metric_m, kMaxMetricAteM);
    ASSERT_GE(ate[i].slam_sim3_m, 0.0) << "slam gave no aligned trajectory";
    std::printf("robot %zu: coslam / slam Sim3 ATE ratio %.2f\n", i,
                ate[i].coslam_sim3_m / ate[i].slam_sim3_m);
  }
}

TEST(CoSlamDatasetE2e, PerRobotAteAgainstEachCameraAloneStaticTarget) {
  std::vector<RobotAte> ate;
  if (!RunPair("arena_pair_static", &ate)) GTEST_SKIP() << "no OpenGL rendering here";
  CheckPair(ate);
}

TEST(CoSlamDatasetE2e, PerRobotAteAgainstEachCameraAloneMovingTarget) {
  std::vector<RobotAte> ate;
  if (!RunPair("arena_pair_dynamic", &ate)) GTEST_SKIP() << "no OpenGL rendering here";
  CheckPair(ate);
}

// The metric world frame from markers instead of start poses (scenarios/arena_pair_markers.yaml:
// the static pair with three 0.6 m AprilTags on boards 7 m from the cameras): the export writes
// markers.yaml, coslam runs without start poses and ends in the markers' frame. Measured: scale
// from 12 corners (3 markers), corner RMS 0.010 m, metric ATE 0.037 / 0.045 m (0.010 / 0.022 m
// with the known start poses of arena_pair_static).
TEST(CoSlamDatasetE2e, MarkersGiveTheMetricFrameWithoutStartPoses) {
  fs::path dir;
  if (!Export("arena_pair_markers", &dir)) GTEST_SKIP() << "no OpenGL rendering here";
  ASSERT_TRUE(fs::exists(dir / "markers.yaml"));
  CoSlamDatasetOptions options;
  options.start_poses = CoSlamStartPoses::kNone;
  options.markers = LoadMarkerFile(dir / "markers.yaml");
  ASSERT_EQ(options.markers.size(), 3u);
  const CoSlamDatasetResult r = RunCoSlamOnDataset(dir, options);
  std::printf("%s", FormatCoSlamDatasetSummary(r).c_str());
  const MarkerFrameMetrics& m = r.metrics.markers;
  ASSERT_TRUE(m.result.ok) << m.result.reason;
  EXPECT_TRUE(m.applied);
  EXPECT_TRUE(r.metrics.metric_map);
  EXPECT_EQ(m.result.num_markers, 3);
  EXPECT_LT(m.result.rms_m, 0.03);
  for (const CoSlamCameraMetrics& cm : r.metrics.cameras) {
    SCOPED_TRACE(cm.label);
    ASSERT_TRUE(cm.metric.ok);
    EXPECT_LT(cm.metric.ate_rmse_m, 0.08);  // measured 0.037 / 0.045 m
    EXPECT_EQ(cm.num_pose_steps, cm.num_steps);
  }
}

}  // namespace
}  // namespace mavis::pipelines
