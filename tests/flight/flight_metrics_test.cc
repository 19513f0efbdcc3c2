// FlightMetrics (pipelines/flight_metrics.h) on hand-made flights with known answers, and the
// run folder files (pipelines/run_folder.h).

#include "mavis/pipelines/flight_metrics.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mavis/base/errors.h"
#include "mavis/io/tum_trajectory.h"
#include "mavis/pipelines/run_folder.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

constexpr double kDeg = std::numbers::pi / 180.0;

// 10 s at 100 Hz along +x at 0.5 m/s (5 m). The estimate's position error grows as 0.01 m/s
// along x (0.1 m at the end: 2 % of the distance); its velocity is off by (0.03, 0.04) m/s
// (horizontal RMSE 0.05); its tilt by 1 deg about x; its yaw by 2 deg.
VoFlightResult LineFlight() {
  VoFlightResult r;
  r.scenario = "line";
  r.start_ns = 1'000'000'000;
  r.waypoints = {{.p_world = Eigen::Vector3d(5, 0, 1)}, {.p_world = Eigen::Vector3d(5, 1, 1)}};
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.01 * k;
    FlightSample s;
    s.t_ns = r.start_ns + FromSeconds(t);
    s.p_true = Eigen::Vector3d(0.5 * t, 0, 1);
    s.v_true = Eigen::Vector3d(0.5, 0, 0);
    s.R_true = SO3d();
    s.p_est = s.p_true + Eigen::Vector3d(0.01 * t, 0, 0);
    s.v_est = s.v_true + Eigen::Vector3d(0.03, 0.04, 0);
    s.R_est = SO3d::RotZ(2 * kDeg) * SO3d::RotX(1 * kDeg);
    s.p_ref = Eigen::Vector3d(5, 0, 1);
    s.controller_ms = 0.25;
    r.samples.push_back(s);
    r.estimate.push_back({s.t_ns, SE3d(s.R_est, s.p_est)});
    r.ground_truth.push_back({s.t_ns, SE3d(s.R_true, s.p_true)});
  }
  // Waypoint 0 declared reached at t = 10 s with the vehicle 0.1 m short of it (truth).
  r.reached.push_back({.index = 0,
                       .t_ns = r.samples.back().t_ns,
                       .p_waypoint = r.waypoints[0].p_world,
                       .p_true = r.samples.back().p_true,
                       .p_est = r.samples.back().p_est});
  for (int k = 1; k <= 20; ++k) {
    NavigatorFrame f;
    f.t_ns = r.start_ns + k * 20'000'000;
    f.vo_ms = k;  // 1 .. 20 ms
    f.kf_ms = 0.1;
    f.kf_status = fusion::FilterStatus::kAccepted;
    f.t_velocity_ns = f.t_ns - 10'000'000;
    f.v_world_vo = Eigen::Vector3d(0.5, 0.1, 0);  // 0.1 m/s off across the track
    r.frames.push_back(f);
  }
  r.counts.frames = 20;
  r.counts.vo_status["ok"] = 20;
  r.simulated_s = 10.0;
  r.wall_time_s = 2.0;
  r.mission_complete = false;
  return r;
}

TEST(FlightMetrics, KnownAnswersOfALineFlight) {
  const FlightMetrics m = ComputeFlightMetrics(LineFlight(), {.mission = "waypoints"});
  EXPECT_NEAR(m.distance_m, 5.0, 1e-9);
  EXPECT_NEAR(m.velocity_rmse_mps, 0.05, 1e-12);
  EXPECT_NEAR(m.vo_velocity_rmse_mps, 0.1, 1e-9);
  EXPECT_EQ(m.vo_velocity_count, 20);
  EXPECT_NEAR(m.final_position_error_m, 0.1, 1e-9);
  EXPECT_NEAR(m.drift_percent, 2.0, 1e-7);
  EXPECT_NEAR(m.max_position_error_m, 0.1, 1e-9);
  EXPECT_FALSE(m.has_hover);
  EXPECT_NEAR(m.ahrs_tilt_rms_deg, 1.0, 1e-6);
  EXPECT_NEAR(m.ahrs_tilt_max_deg, 1.0, 1e-6);
  EXPECT_NEAR(m.ahrs_final_yaw_error_deg, 2.0, 1e-6);
  ASSERT_EQ(m.waypoints.size(), 2u);
  EXPECT_TRUE(m.waypoints[0].reached);
  EXPECT_NEAR(m.waypoints[0].true_error_m, 0.0, 1e-9);  // p_true(10 s) = (5, 0, 1)
  EXPECT_NEAR(m.waypoints[0].estimate_error_m, 0.1, 1e-9);
  EXPECT_NEAR(m.waypoints[0].t_s, 10.0, 1e-9);
  EXPECT_FALSE(m.waypoints[1].reached);
  EXPECT_NEAR(m.waypoints[1].closest_m, 1.0, 1e-9);
  EXPECT_EQ(m.num_waypoints_reached, 1);
  EXPECT_TRUE(m.ate_ok);
  // The position error grows linearly to 0.1 m: RMS 0.1 / sqrt(3) over the uniform samples.
  EXPECT_NEAR(m.ate_rmse_m, 0.1 / std::sqrt(3.0), 2e-4);
  EXPECT_NEAR(m.vo_timing.mean_ms, 10.5, 1e-9);
  EXPECT_NEAR(m.vo_timing.max_ms, 20.0, 1e-9);
  EXPECT_NEAR(m.simulated_s_per_wall_s, 5.0, 1e-12);
  EXPECT_EQ(m.vo_status.at("ok"), 20);
}

TEST(FlightMetrics, HoverErrorFromSettle) {
  VoFlightResult r = LineFlight();
  for (FlightSample& s : r.samples) {
    const double t = ToSeconds(s.t_ns - r.start_ns);
    s.p_ref = Eigen::Vector3d(0, 0, 1);
    // 1 m off before settling, then (0.03, 0, 0.04): 3D RMS 0.05, horizontal 0.03.
    s.p_true = t < 2.0 ? Eigen::Vector3d(1, 0, 1) : Eigen::Vector3d(0.03, 0, 1.04);
  }
  const FlightMetrics m = ComputeFlightMetrics(r, {.settle_s = 2.0, .mission = "hover"});
  EXPECT_TRUE(m.has_hover);
  EXPECT_NEAR(m.hover_rms_m, 0.05, 1e-12);
  EXPECT_NEAR(m.hover_rms_xy_m, 0.03, 1e-12);
  EXPECT_NEAR(m.hover_max_m, 0.05, 1e-12);
  EXPECT_NEAR(m.max_altitude_error_m, 0.04, 1e-12);
}

TEST(FlightMetrics, BlackoutDriftIsTheErrorGrownOverTheWindow) {
  const FlightMetrics m = ComputeFlightMetrics(
      LineFlight(), {.camera_blackouts = {{.start_s = 4.0, .duration_s = 1.0}}});
  ASSERT_EQ(m.blackout_drift_m.size(), 1u);
  EXPECT_NEAR(m.blackout_drift_m[0], 0.01, 1e-9);  // 0.05 m at 5 s minus 0.04 m at 4 s
  EXPECT_NEAR(m.max_blackout_drift_m, 0.01, 1e-9);
}

TEST(FlightMetrics, EmptyFlightIsAllZero) {
  VoFlightResult r;
  const FlightMetrics m = ComputeFlightMetrics(r, {});
  EXPECT_EQ(m.velocity_rmse_mps, 0.0);
  EXPECT_EQ(m.distance_m, 0.0);
  EXPECT_FALSE(m.ate_ok);
}

TEST(FlightMetrics, JsonHoldsTheNumbers) {
  const FlightMetrics m = ComputeFlightMetrics(LineFlight(), {.mission = "square"});
  const nlohmann::json j = nlohmann::json::parse(FlightMetricsJson(m));
  EXPECT_NEAR(j.at("velocity_rmse_mps").get<double>(), 0.05, 1e-12);
  EXPECT_NEAR(j.at("drift_percent").get<double>(), 2.0, 1e-7);
  EXPECT_EQ(j.at("mission").get<std::string>(), "square");
  EXPECT_EQ(j.at("waypoints").size(), 2u);
  EXPECT_TRUE(j.at("ate").at("ok").get<bool>());
  EXPECT_EQ(j.at("vo_status").at("ok").get<int>(), 20);
  EXPECT_FALSE(j.contains("hover"));
  EXPECT_THAT(FormatFlightSummary(m), HasSubstr("2.00 % of distance"));
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RunFolder, WritesEveryFile) {
  const std::filesystem::path out = testing::TestTempDir() / "run";
  std::filesystem::remove_all(out);  // from an earlier run of the test
  PrepareRunFolder(out, false);
  const VoFlightResult r = LineFlight();
  const std::filesystem::path scenario = testing::WriteTestFile("s.yaml", "name: line\n");
  WriteFlightRun(out, r, ComputeFlightMetrics(r, {}), scenario);
  for (const char* name : {"estimate.tum", "groundtruth.tum", "metrics.json", "timing.csv",
                           "flight.csv", "frames.csv", "scenario.yaml"}) {
    EXPECT_TRUE(std::filesystem::exists(out / name)) << name;
  }
  const Trajectory estimate = io::ReadTumTrajectory(out / "estimate.tum");
  ASSERT_EQ(estimate.size(), r.estimate.size());
  EXPECT_NEAR(estimate.back().T_world_x.translation().x(), 5.1, 1e-12);
  EXPECT_EQ(estimate.back().t_ns, r.estimate.back().t_ns);
  const std::string timing = ReadFile(out / "timing.csv");
  EXPECT_THAT(timing, StartsWith("# t [s],vo [ms],kf [ms],controller [ms]\n"));
  // First frame at 0.02 s: the control ticks at 0, 0.01 and 0.02 s belong to it.
  EXPECT_THAT(timing, HasSubstr("\n0.02,1,0.1,0.75"));
  const std::string flight = ReadFile(out / "flight.csv");
  EXPECT_EQ(std::count(flight.begin(), flight.end(), '\n'), 1 + 1001);
  EXPECT_EQ(ReadFile(out / "scenario.yaml"), "name: line\n");
  // A second run into the same folder needs overwrite.
  EXPECT_THAT([&] { PrepareRunFolder(out, false); },
              ThrowsMessage<InputError>(HasSubstr("not empty")));
  EXPECT_NO_THROW(PrepareRunFolder(out, true));
}

TEST(RunFolder, MissingPythonIsAMessageNotAnError) {
  const std::filesystem::path out = testing::TestTempDir() / "run";
  const FigureRun run = RunFigureScript("/nonexistent/python3", "scripts/plot_flight.py", out);
  EXPECT_FALSE(run.ran);
  EXPECT_THAT(run.message, HasSubstr("not found"));
}

}  // namespace
}  // namespace mavis::pipelines
