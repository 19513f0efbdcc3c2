// Closed-loop scenario tests of thesis ch. 3 (CTest label e2e): the 50 g quadrotor flies the
// shipped scenarios in the simulator on its own VO estimate (never on ground truth), and the
// targets are checked against the World's truth. Each test asserts the target of the issue and
// a tighter regression bound (about three times the number measured at seed 1 on the reference
// machine, noted beside it), so a slow degradation fails long before the target does.
// Each flight costs a few seconds of CPU (rendering 160x120 at 60 Hz on llvmpipe included).
// Without OpenGL (no EGL device) the tests skip with the reason.

#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/pipelines/flight_metrics.h"
#include "mavis/pipelines/run_folder.h"
#include "mavis/pipelines/sim_export.h"
#include "mavis/pipelines/vo_dataset_run.h"
#include "mavis/pipelines/vo_flight.h"
#include "mavis/pipelines/vo_flight_scenario.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

struct Flown {
  VoFlightResult result;
  FlightMetrics metrics;
};

// Flies scenarios/<name>.yaml (optionally shortened). Skips the test when there is no OpenGL.
bool Fly(const std::string& name, Flown* out, double duration_s = 0.0) {
  ScenarioOverrides overrides;
  if (duration_s > 0.0) overrides.duration_s = duration_s;
  const FlightScenario f = LoadFlightScenario("scenarios/" + name + ".yaml", overrides);
  try {
    out->result = RunVoFlight(f.scenario, f.flight);
  } catch (const UserError& e) {
    if (std::string(e.what()).find("OpenGL") != std::string::npos ||
        std::string(e.what()).find("EGL") != std::string::npos) {
      return false;
    }
    throw;
  }
  out->metrics =
      ComputeFlightMetrics(out->result, {.settle_s = f.flight.settle_s,
                                         .camera_blackouts = f.flight.camera_blackouts,
                                         .mission = MissionTypeName(f.flight.mission.type)});
  return true;
}

int VoOk(const FlightMetrics& m) { return m.vo_status.count("ok") ? m.vo_status.at("ok") : 0; }

TEST(VoFlight, HoversTwentySecondsWithinFiveCentimetres) {
  Flown f;
  if (!Fly("ultralight_hover", &f, 20.0)) GTEST_SKIP() << "no OpenGL renderer";
  const FlightMetrics& m = f.metrics;
  EXPECT_FALSE(m.aborted) << m.abort_reason;
  EXPECT_NEAR(m.duration_s, 20.0, 0.011);
  EXPECT_LE(m.hover_rms_m, 0.05);   // target
  EXPECT_LE(m.hover_rms_m, 0.015);  // measured 0.005
  EXPECT_LE(m.hover_max_m, 0.05);   // measured 0.015
  EXPECT_LE(m.velocity_rmse_mps, 0.05);
  EXPECT_LE(m.velocity_rmse_mps, 0.01);  // measured 0.003
  EXPECT_GE(VoOk(m), m.frames - 2);      // measured 1199 of 1200
  EXPECT_LE(m.coasting_s, 0.05);         // only before the first VO velocity
  // The onboard AHRS (Mahony with the filter's acceleration removed) against the truth.
  EXPECT_LE(m.ahrs_tilt_rms_deg, 0.25);        // measured 0.06
  EXPECT_LE(m.ahrs_tilt_max_deg, 0.75);        // measured 0.23
  EXPECT_LE(m.ahrs_final_yaw_error_deg, 0.5);  // measured 0.10: the gyro alone
}

TEST(VoFlight, FliesTheSquareReachingEveryCornerWithinTenCentimetres) {
  Flown f;
  if (!Fly("ultralight_square", &f)) GTEST_SKIP() << "no OpenGL renderer";
  const FlightMetrics& m = f.metrics;
  EXPECT_TRUE(m.mission_complete);
  ASSERT_EQ(m.waypoints.size(), 5u);
  EXPECT_EQ(m.num_waypoints_reached, 5);
  EXPECT_LE(m.max_waypoint_error_m, 0.10);   // target
  EXPECT_LE(m.max_waypoint_error_m, 0.045);  // measured 0.014
  EXPECT_NEAR(m.distance_m, 4.0, 0.1);
  EXPECT_LE(m.drift_percent, 2.0);  // target
  EXPECT_LE(m.drift_percent, 0.6);  // measured 0.17
  EXPECT_LE(m.velocity_rmse_mps, 0.05);
  EXPECT_LE(m.velocity_rmse_mps, 0.02);     // measured 0.006
  EXPECT_LE(m.vo_velocity_rmse_mps, 0.03);  // measured 0.008
  EXPECT_LE(m.ate_rmse_m, 0.03);            // measured 0.008
  EXPECT_LE(m.ahrs_tilt_rms_deg, 0.35);     // measured 0.11
  // Cruise at the mission's 0.5 m/s: four 1 m sides and the holds take ~11 s.
  ASSERT_FALSE(m.waypoints.empty());
  EXPECT_LT(m.waypoints.back().t_s, 14.0);  // measured 11.4
}

TEST(VoFlight, LawnmowerDriftsLessThanTwoPercentOfSeventeenMetres) {
  Flown f;
  if (!Fly("ultralight_lawnmower", &f)) GTEST_SKIP() << "no OpenGL renderer";
  const FlightMetrics& m = f.metrics;
  EXPECT_TRUE(m.mission_complete);
  EXPECT_EQ(m.num_waypoints_reached, 10);
  EXPECT_NEAR(m.distance_m, 17.0, 0.3);
  EXPECT_LE(m.drift_percent, 2.0);                                // target
  EXPECT_LE(m.max_position_error_m / m.distance_m * 100.0, 0.5);  // worst along the way
  EXPECT_LE(m.max_waypoint_error_m, 0.10);                        // measured 0.029
  EXPECT_LE(m.velocity_rmse_mps, 0.02);                           // measured 0.007
}

TEST(VoFlight, StaysStableThroughAOneSecondCameraBlackout) {
  Flown f;
  if (!Fly("ultralight_blackout", &f)) GTEST_SKIP() << "no OpenGL renderer";
  const FlightMetrics& m = f.metrics;
  EXPECT_EQ(m.frames_dropped, 60);  // 1 s at 60 Hz
  EXPECT_GT(m.coasting_s, 0.5);     // the filter really flew on the IMU alone
  EXPECT_EQ(m.failsafe_s, 0.0);     // ... but not long enough to give up the position loop
  ASSERT_EQ(m.blackout_drift_m.size(), 1u);
  EXPECT_LE(m.max_blackout_drift_m, 0.03);  // measured 0.008 over 1 s at 0.5 m/s
  EXPECT_TRUE(m.mission_complete);
  EXPECT_EQ(m.num_waypoints_reached, 5);
  EXPECT_LE(m.max_waypoint_error_m, 0.10);                    // measured 0.020
  EXPECT_LE(m.drift_percent, 2.0);                            // measured 0.36
  EXPECT_LE(m.max_tilt_deg, 17.0);                            // no violent recovery
  EXPECT_GE(f.result.counts.vo_status.at("first_frame"), 2);  // VO restarted after the gap
}

TEST(VoFlight, StaysStableOverATwentyCentimetreFloorStep) {
  Flown f;
  if (!Fly("ultralight_floor_step", &f)) GTEST_SKIP() << "no OpenGL renderer";
  const FlightMetrics& m = f.metrics;
  EXPECT_TRUE(m.mission_complete);
  EXPECT_EQ(m.num_waypoints_reached, 2);
  EXPECT_LE(m.max_waypoint_error_m, 0.10);  // measured 0.064
  // Four edges crossed: the filter re-based its floor four times and held the altitude above
  // the start floor (it neither climbed nor dipped by the step's 20 cm).
  EXPECT_EQ(m.floor_rebases, 4);
  EXPECT_LE(m.max_altitude_error_m, 0.08);  // measured 0.028
  EXPECT_GE(m.min_altitude_m, 0.9);         // measured 0.987
  EXPECT_LE(m.velocity_rmse_mps, 0.05);     // measured 0.026: scale errors at the edges
  EXPECT_LE(m.max_position_error_m, 0.12);  // measured 0.054
  EXPECT_LE(m.drift_percent, 2.0);          // measured 0.11
}

TEST(VoFlight, SameScenarioSameFlight) {
  Flown a, b;
  if (!Fly("ultralight_square", &a, 2.0)) GTEST_SKIP() << "no OpenGL renderer";
  if (!Fly("ultralight_square", &b, 2.0)) GTEST_SKIP() << "no OpenGL renderer";
  ASSERT_EQ(a.result.estimate.size(), b.result.estimate.size());
  for (std::size_t i = 0; i < a.result.estimate.size(); ++i) {
    ASSERT_EQ(a.result.estimate[i].T_world_x.translation(),
              b.result.estimate[i].T_world_x.translation())
        << "pose " << i;
  }
  EXPECT_EQ(a.result.samples.back().p_true, b.result.samples.back().p_true);
}

TEST(VoFlight, RefusesVehiclesItCannotFly) {
  // floor_lawnmower's quadrotor flies a reference trajectory with its onboard controller.
  ScenarioOverrides one_second;
  one_second.duration_s = 1.0;
  const FlightScenario f = LoadFlightScenario("scenarios/floor_lawnmower.yaml", one_second);
  EXPECT_THAT([&] { RunVoFlight(f.scenario, f.flight); },
              ThrowsMessage<InvalidOptions>(HasSubstr("flies a trajectory")));
  VoFlightOptions other = f.flight;
  other.vehicle = "mav7";
  EXPECT_THAT([&] { RunVoFlight(f.scenario, other); },
              ThrowsMessage<InvalidOptions>(HasSubstr("no vehicle 'mav7'")));
}

TEST(VoFlight, WritesTheRunFolder) {
  Flown f;
  if (!Fly("ultralight_hover", &f, 1.0)) GTEST_SKIP() << "no OpenGL renderer";
  const std::filesystem::path out = testing::TestTempDir() / "hover_run";
  PrepareRunFolder(out, true);
  WriteFlightRun(out, f.result, f.metrics, "scenarios/ultralight_hover.yaml");
  for (const char* name : {"estimate.tum", "groundtruth.tum", "metrics.json", "timing.csv",
                           "flight.csv", "frames.csv", "scenario.yaml"}) {
    EXPECT_TRUE(std::filesystem::exists(out / name)) << name;
  }
  EXPECT_EQ(f.result.estimate.size(), 100u);      // 1 s of 100 Hz control ticks
  EXPECT_EQ(f.result.ground_truth.size(), 201u);  // the 200 Hz ground-truth sensor, 0 to 1 s
}

// `mavis vo DATASET`: the same estimator open-loop on a recorded (exported) flight.
TEST(VoDatasetRun, RecordedLawnmowerDriftsLessThanTwoPercent) {
  const std::filesystem::path dir = testing::TestTempDir() / "lawnmower_dataset";
  std::filesystem::remove_all(dir);
  ScenarioOverrides twelve_seconds;
  twelve_seconds.duration_s = 12.0;
  const sim::Scenario scenario =
      LoadScenarioWithOverrides("scenarios/floor_lawnmower.yaml", twelve_seconds);
  try {
    ExportScenario(scenario, dir, {.write_scene_mesh = false});
  } catch (const UserError& e) {
    if (std::string(e.what()).find("OpenGL") != std::string::npos) GTEST_SKIP() << e.what();
    throw;
  }
  const VoDatasetRunResult r = RunVoOnDataset(dir);
  const VoDatasetMetrics& m = r.metrics;
  RecordProperty("drift_percent", std::to_string(m.drift_percent));
  RecordProperty("velocity_rmse_mps", std::to_string(m.velocity_rmse_mps));
  RecordProperty("vo_velocity_rmse_mps", std::to_string(m.vo_velocity_rmse_mps));
  RecordProperty("ate_rmse_m", std::to_string(m.ate_rmse_m));
  ASSERT_TRUE(m.has_ground_truth);
  EXPECT_EQ(r.camera, "cam0");
  EXPECT_EQ(r.sonar, "sonar0");
  EXPECT_GT(m.distance_m, 5.0);
  EXPECT_GE(r.counts.vo_status.at("ok"), r.counts.frames - 5);
  EXPECT_LE(m.drift_percent, 2.0);
  EXPECT_LE(m.velocity_rmse_mps, 0.05);
  EXPECT_LE(m.vo_velocity_rmse_mps, 0.05);
  EXPECT_LE(m.ate_rmse_m, 0.10);
  const std::filesystem::path out = testing::TestTempDir() / "lawnmower_vo";
  PrepareRunFolder(out, true);
  WriteVoDatasetRun(out, r);
  EXPECT_TRUE(std::filesystem::exists(out / "estimate.tum"));
  EXPECT_TRUE(std::filesystem::exists(out / "groundtruth.tum"));
  EXPECT_TRUE(std::filesystem::exists(out / "metrics.json"));
}

TEST(VoDatasetRun, DatasetWithoutSonarIsAnInputError) {
  const std::filesystem::path dir = testing::TestTempDir() / "no_sonar";
  std::filesystem::remove_all(dir);
  ScenarioOverrides half_second;
  half_second.duration_s = 0.5;
  sim::Scenario scenario = LoadScenarioWithOverrides("scenarios/floor_lawnmower.yaml", half_second);
  scenario.world.vehicles[0].sensors.sonar.reset();
  ExportScenario(scenario, dir, {.write_images = false, .write_scene_mesh = false});
  EXPECT_THAT([&] { RunVoOnDataset(dir); }, ThrowsMessage<InputError>(HasSubstr("no sonar")));
}

}  // namespace
}  // namespace mavis::pipelines
