// The monocular SLAM end to end on simulated flights (thesis ch. 4 targets, short versions):
// the first 16 s of scenarios/room_slam_medium.yaml (room scene, forward 640x360 camera at
// 20 Hz, 0.8 m/s) are exported once as an EuRoC dataset in the test's temp folder, then
//  - tracked start to end with ATE <= 1 % of the path after Sim(3) alignment, initialised
//    within 2 s of the camera starting to move;
//  - with 1 s of black frames injected at 8 s: relocalised within 1 s of the images returning;
//  - its map saved and a second flight (hovering, shaken, near where the first flight was at
//    4 s, in another direction) relocalised into the loaded map, its poses agreeing with the
//    truth through the first flight's alignment; and ten short second flights at other places,
//    offsets, headings and image noise, at least nine of which must do the same;
//  - twice in single-thread mode: identical trajectories.
// The full 60 s x 3 levels x 5 seeds sweep is scripts/slam_sweep.sh (numbers in docs/slam.md).

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <memory>
#include <numbers>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/pipelines/sim_export.h"
#include "mavis/pipelines/slam_run.h"
#include "mavis/sim/scenario.h"
#include "mavis/sim/trajectory_generators.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

namespace fs = std::filesystem;

constexpr double kFlightS = 16.0;

// Exports `scenario` once: every case runs in its own process (gtest_discover_tests), so the
// export is kept under the temp folder, named by `key` (what defines it), and written under a
// temporary name first so that cases run in parallel never read half an export. nullopt (with
// the reason) when this machine cannot render.
std::optional<fs::path> Export(const sim::Scenario& scenario, const std::string& key,
                               std::string* why) {
  const fs::path out =
      fs::temp_directory_path() /
      fmt::format("mavis_slam_e2e_{}_{:016x}", scenario.name, std::hash<std::string>{}(key));
  if (fs::exists(out / "mav0" / "cam0" / "data.csv")) return out;
  const fs::path partial = fs::path(out.string() + fmt::format(".partial{}", ::getpid()));
  fs::remove_all(partial);
  try {
    SimExportOptions options;
    options.write_scene_mesh = false;
    const SimExportSummary s = ExportScenario(scenario, partial, options);
    std::cout << fmt::format("exported {}: {} images in {:.1f} s\n", scenario.name, s.num_images,
                             s.wall_time_s);
  } catch (const InputError&) {
    throw;
  } catch (const UserError& e) {
    *why = e.what();
    return std::nullopt;
  }
  std::error_code ec;
  fs::rename(partial, out, ec);
  if (ec) fs::remove_all(partial);  // another case was first
  return out;
}

std::string FileText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class SlamE2e : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path path = "scenarios/room_slam_medium.yaml";
    if (!fs::exists(path)) {
      skip_reason_ = "no scenario " + path.string();
      return;
    }
    scenario_ = LoadScenarioWithOverrides(path, {.duration_s = kFlightS, .seed = std::nullopt});
    const std::string key = fmt::format("{} {}", FileText(path), kFlightS);
    std::optional<fs::path> d = Export(scenario_, key, &skip_reason_);
    if (d) dataset_ = *d;
  }

  void SetUp() override {
    if (dataset_.empty()) GTEST_SKIP() << "no OpenGL rendering: " << skip_reason_;
  }

  static SlamRunOptions SingleThread() {
    SlamRunOptions options;
    options.slam.mapping_thread = false;
    return options;
  }

  static void Print(const SlamRunResult& r) { std::cout << FormatSlamSummary(r); }

  static sim::Scenario scenario_;
  static fs::path dataset_;
  static std::string skip_reason_;
};

sim::Scenario SlamE2e::scenario_;
fs::path SlamE2e::dataset_;
std::string SlamE2e::skip_reason_;

TEST_F(SlamE2e, RoomFlightWithinOnePercentOfThePath) {
  const SlamRunResult r = RunSlamOnDataset(dataset_, SingleThread());
  Print(r);
  const SlamRunMetrics& m = r.metrics;
  ASSERT_TRUE(m.has_ground_truth);
  EXPECT_GT(m.path_length_m, 5.0);  // the flight moves: 0.8 m/s nominal
  ASSERT_TRUE(m.initialised) << m.last_reason;
  EXPECT_GE(m.motion_start_s, 0.0);
  EXPECT_LE(m.init_after_motion_s, 2.0);
  EXPECT_TRUE(m.tracked_to_end) << r.frames.back().reason;
  EXPECT_EQ(m.num_lost_frames, 0);
  ASSERT_TRUE(m.frames.ok) << m.frames.reason;
  EXPECT_LE(m.frames.ate_percent, 1.0) << m.frames.ate_rmse_m << " m of " << m.path_length_m;
  ASSERT_TRUE(m.keyframes.ok) << m.keyframes.reason;
  EXPECT_LE(m.keyframes.ate_percent, 1.0);
  EXPECT_GE(m.num_keyframes, 5);
  EXPECT_GE(m.num_map_points, 200);
  // Health is reported on tracked frames.
  EXPECT_GT(m.mean_health_inliers, 30.0);
  EXPECT_LT(m.mean_reprojection_rms_px, 2.0);
}

TEST_F(SlamE2e, BlackoutRelocalisesWithinOneSecond) {
  SlamRunOptions options = SingleThread();
  options.black_frames = {{.start_s = 8.0, .duration_s = 1.0}};
  const SlamRunResult r = RunSlamOnDataset(dataset_, options);
  Print(r);
  const SlamRunMetrics& m = r.metrics;
  EXPECT_NEAR(m.num_black_frames, 20, 1);
  ASSERT_EQ(m.blackouts.size(), 1u);
  const BlackoutRecovery& b = m.blackouts.front();
  EXPECT_TRUE(b.lost) << "black frames must not be tracked";
  ASSERT_TRUE(b.recovered);
  EXPECT_TRUE(b.relocalised);
  EXPECT_LE(b.recovery_s, 1.0);
  // No pose is made up for a black frame.
  for (std::size_t i = 0; i < r.frames.size(); ++i) {
    if (r.black[i]) {
      EXPECT_FALSE(r.frames[i].pose_valid) << "black frame " << i;
    }
  }
  ASSERT_TRUE(m.frames.ok) << m.frames.reason;
  EXPECT_LE(m.frames.ate_percent, 1.0);
}

// One second flight: hovering (shaken) near where the first flight was at `at_s`, offset and
// turned, with its own image noise, relocalised into the first flight's saved map.
struct RevisitTrial {
  double at_s = 4.0;
  Eigen::Vector3d offset_world = Eigen::Vector3d(0.0, 0.3, 0.1);
  double yaw_offset_deg = 15.0;
  double duration_s = 6.0;
  std::uint64_t noise_seed = 2;
};

struct RevisitOutcome {
  bool relocalised = false;
  double first_reloc_s = -1.0;
  int num_pose_frames = 0;
  int num_frames = 0;
  double ate_in_first_map_m = -1.0;  // through the first flight's Sim(3) alignment
  std::string why;
};

class SlamE2eReuse : public SlamE2e {
 protected:
  // The first flight once per process, its map saved.
  static const SlamRunResult& FirstFlight(const fs::path& map) {
    static std::optional<SlamRunResult> first;
    if (!first) {
      SlamRunOptions options = SingleThread();
      options.save_map = map;
      first = RunSlamOnDataset(dataset_, options);
    }
    return *first;
  }

  static RevisitOutcome Revisit(const SlamRunResult& a, const fs::path& map,
                                const RevisitTrial& trial) {
    RevisitOutcome out;
    const StampedPose* at = nullptr;
    for (const StampedPose& p : a.ground_truth) {
      if (p.t_ns - a.start_ns >= FromSeconds(trial.at_s)) {
        at = &p;
        break;
      }
    }
    if (at == nullptr) {
      out.why = "no ground truth at the revisit time";
      return out;
    }
    const SE3d T_world_body =
        at->T_world_x *
        scenario_.world.vehicles[0].sensors.cameras[0].calibration().T_body_cam.inverse();
    const Eigen::Matrix3d R = T_world_body.rotation().matrix();
    sim::HoverOptions hover;
    hover.position_world = T_world_body.translation() + trial.offset_world;
    hover.yaw_rad = std::atan2(R(1, 0), R(0, 0)) + trial.yaw_offset_deg * std::numbers::pi / 180.0;
    hover.duration_s = trial.duration_s;
    hover.excitation = {.amplitude_m = 0.15, .yaw_amplitude_rad = 0.1, .frequency_hz = 0.4};
    sim::Scenario second = scenario_;
    second.name = "room_slam_revisit";
    second.duration_ns = FromSeconds(trial.duration_s);
    second.seed = trial.noise_seed;
    second.world.vehicles[0].reference = std::make_shared<sim::HoverTrajectory>(hover);
    std::string why;
    const std::optional<fs::path> b_dir = Export(
        second,
        fmt::format("{} {} {} {} {} {} {}", FileText("scenarios/room_slam_medium.yaml"),
                    hover.position_world.x(), hover.position_world.y(), hover.position_world.z(),
                    hover.yaw_rad, hover.duration_s, trial.noise_seed),
        &why);
    if (!b_dir) {
      out.why = why;
      return out;
    }
    SlamRunOptions reuse = SingleThread();
    reuse.load_map = map;
    const SlamRunResult b = RunSlamOnDataset(*b_dir, reuse);
    out.num_frames = b.metrics.num_frames;
    out.num_pose_frames = b.metrics.num_pose_frames;
    for (const slam::FrameResult& f : b.frames) {
      if (f.state == slam::TrackingState::kRelocalised) {
        out.relocalised = true;
        out.first_reloc_s = ToSeconds(f.t_ns - b.start_ns);
        break;
      }
    }
    if (!out.relocalised) {
      out.why = b.metrics.last_reason;
      return out;
    }
    const SlamTrajectoryErrors in_a =
        ComputeSlamErrors(b.ground_truth, b.frame_trajectory, 20, a.metrics.frames.S_world_map);
    if (!in_a.ok) {
      out.why = in_a.reason;
      return out;
    }
    out.ate_in_first_map_m = in_a.ate_rmse_m;
    return out;
  }

  // The target: relocalised within 2 s, and the first flight's alignment carries the second
  // flight's poses onto the truth within 0.10 m RMS (the map's scale and frame were kept).
  static bool Succeeded(const RevisitOutcome& o) {
    return o.relocalised && o.first_reloc_s <= 2.0 && o.ate_in_first_map_m >= 0.0 &&
           o.ate_in_first_map_m <= 0.10;
  }
};

TEST_F(SlamE2eReuse, SecondFlightRelocalisesIntoTheSavedMap) {
  const fs::path map = testing::TestTempDir() / "room.map";
  const SlamRunResult& a = FirstFlight(map);
  ASSERT_TRUE(a.metrics.frames.ok) << a.metrics.frames.reason;
  ASSERT_TRUE(fs::exists(map));
  // Hovering 0.3 m beside where the first flight was at 4 s, turned 15 deg, shaken.
  const RevisitOutcome o = Revisit(a, map, {});
  std::cout << fmt::format(
      "second flight: relocalised {} at {:.2f} s, {} of {} frames with a pose, through the "
      "first flight's alignment ATE {:.3f} m {}\n",
      o.relocalised, o.first_reloc_s, o.num_pose_frames, o.num_frames, o.ate_in_first_map_m, o.why);
  ASSERT_TRUE(o.relocalised) << o.why;
  EXPECT_LE(o.first_reloc_s, 2.0);
  EXPECT_GE(o.num_pose_frames, o.num_frames * 8 / 10);
  ASSERT_GE(o.ate_in_first_map_m, 0.0) << o.why;
  EXPECT_LE(o.ate_in_first_map_m, 0.10);
}

// The rate: relocalisation into a saved map from a second flight in >= 90 % of trials.
// Ten short second flights at other places of the first flight (2 s to 14 s), other offsets,
// headings and image noise.
TEST_F(SlamE2eReuse, SecondFlightsRelocaliseInNinetyPercentOfTrials) {
  const fs::path map = testing::TestTempDir() / "room_trials.map";
  const SlamRunResult& a = FirstFlight(map);
  ASSERT_TRUE(a.metrics.frames.ok) << a.metrics.frames.reason;
  constexpr int kTrials = 10;
  int succeeded = 0;
  for (int k = 0; k < kTrials; ++k) {
    RevisitTrial trial;
    trial.at_s = 2.0 + 12.0 * k / (kTrials - 1);
    const double side = (k % 2 == 0 ? 1.0 : -1.0);
    trial.offset_world = Eigen::Vector3d(0.1 * side, 0.3 * side, 0.1 * (k % 3 - 1));
    trial.yaw_offset_deg = side * (5.0 + 2.0 * k);
    trial.duration_s = 2.5;
    trial.noise_seed = 10 + static_cast<std::uint64_t>(k);
    const RevisitOutcome o = Revisit(a, map, trial);
    const bool ok = Succeeded(o);
    succeeded += ok ? 1 : 0;
    std::cout << fmt::format(
        "trial {} (first flight at {:.1f} s, yaw {:+.0f} deg): {} relocalised at {:.2f} s, "
        "ATE through the first flight's alignment {:.3f} m {}\n",
        k, trial.at_s, trial.yaw_offset_deg, ok ? "ok" : "FAILED", o.first_reloc_s,
        o.ate_in_first_map_m, o.why);
  }
  std::cout << fmt::format("{} of {} second flights relocalised into the saved map\n", succeeded,
                           kTrials);
  EXPECT_GE(succeeded, 9);
}

TEST_F(SlamE2e, SingleThreadRunsAreIdentical) {
  SlamRunOptions options = SingleThread();
  options.duration_s = 6.0;
  const SlamRunResult a = RunSlamOnDataset(dataset_, options);
  const SlamRunResult b = RunSlamOnDataset(dataset_, options);
  ASSERT_EQ(a.frame_trajectory.size(), b.frame_trajectory.size());
  ASSERT_GT(a.frame_trajectory.size(), 10u);
  for (std::size_t i = 0; i < a.frame_trajectory.size(); ++i) {
    EXPECT_EQ(a.frame_trajectory[i].t_ns, b.frame_trajectory[i].t_ns);
    EXPECT_EQ(a.frame_trajectory[i].T_world_x.matrix(), b.frame_trajectory[i].T_world_x.matrix())
        << "frame " << i;
  }
}

}  // namespace
}  // namespace mavis::pipelines
