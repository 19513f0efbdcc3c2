// The `flight:` section of the toy-drone SLAM flight (pipelines/drone_flight_scenario.h) and the
// checks RunDroneFlight makes before it builds the world: every problem of a file is an
// InputError naming file:line, bad options are InvalidOptions; nothing here renders.

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/pipelines/drone_flight.h"
#include "mavis/pipelines/drone_flight_scenario.h"
#include "mavis/sim/scenario.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

using ::testing::HasSubstr;

// A complete scenario with the given vehicle preset and flight section body.
std::string Scenario(const std::string& flight, const std::string& preset = "ardrone2",
                     const std::string& sensors = "navdata: {rate_hz: 200}") {
  return "name: t\n"
         "duration_s: 30\n"
         "seed: 1\n"
         "scene: {generator: room, seed: 1}\n"
         "vehicles:\n"
         "  - name: mav0\n"
         "    type: quadrotor\n"
         "    preset: " +
         preset +
         "\n"
         "    start: {position: [-1, -1, 0], yaw_deg: 0, on_ground: true}\n"
         "    sensors:\n"
         "      cameras:\n"
         "        - {name: cam0, preset: front_640x360, rate_hz: 30, latency_s: 0.075}\n"
         "      " +
         sensors +
         "\n"
         "flight:\n" +
         flight;
}

std::string Message(const std::string& text) {
  try {
    ParseDroneFlightSection(text, "f.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(DroneFlightScenario, ParsesEveryKey) {
  const DroneFlightOptions o = ParseDroneFlightSection(
      Scenario("  estimator: slam\n"
               "  altitude_m: 1.5\n"
               "  control_rate_hz: 30\n"
               "  controller_input: truth\n"
               "  plan: A\n"
               "  path: {type: circle, center: [0.5, -1], radius_m: 0.8, laps: 2, speed_mps: 0.3}\n"
               "  init: {hover_s: 3, sideways_m: -0.6, vertical_m: 0.3, max_laps: 2,\n"
               "         sigma_slam: 0.02, min_pairs: 4}\n"
               "  ekf: {slam_position_sigma_m: 0.03, slam_attitude_sigma_deg: 2}\n"
               "  slam: {seed: 7}\n"
               "  events:\n"
               "    - {type: camera_blackout, start_s: 5, duration_s: 1}\n"),
      "f.yaml");
  EXPECT_DOUBLE_EQ(o.altitude_m, 1.5);
  EXPECT_DOUBLE_EQ(o.control_rate_hz, 30.0);
  EXPECT_TRUE(o.controller_on_truth);
  EXPECT_EQ(o.ekf.plan, fusion::DelayPlan::kApplyOnArrival);
  EXPECT_FALSE(o.ekf.slam_map_gravity_aligned);  // the SLAM map is a camera frame
  EXPECT_EQ(o.path.type, DronePathType::kCircle);
  EXPECT_DOUBLE_EQ(o.path.center_xy.x(), 0.5);
  EXPECT_DOUBLE_EQ(o.path.radius_m, 0.8);
  EXPECT_EQ(o.path.laps, 2);
  EXPECT_DOUBLE_EQ(o.path.reference.speed_mps, 0.3);
  EXPECT_DOUBLE_EQ(o.init.sideways_m, -0.6);
  EXPECT_EQ(o.init.init_max_laps, 2);
  EXPECT_EQ(o.init.scale.min_pairs, 4);
  EXPECT_DOUBLE_EQ(o.init.scale.sigma_slam, 0.02);
  EXPECT_DOUBLE_EQ(o.ekf.slam_position_sigma_m, 0.03);
  EXPECT_NEAR(o.ekf.slam_attitude_sigma_rad, 2.0 * 3.14159265358979 / 180.0, 1e-12);
  EXPECT_EQ(o.slam.seed, 7u);
  EXPECT_FALSE(o.slam.mapping_thread);  // deterministic in simulated time
  ASSERT_EQ(o.camera_blackouts.size(), 1u);
  EXPECT_DOUBLE_EQ(o.camera_blackouts[0].start_s, 5.0);
}

TEST(DroneFlightScenario, DefaultsArePlanCOnTheEstimate) {
  const DroneFlightOptions o = ParseDroneFlightSection(Scenario("  estimator: slam\n"), "f.yaml");
  EXPECT_EQ(o.ekf.plan, fusion::DelayPlan::kFrameThenDeadReckon);
  EXPECT_FALSE(o.controller_on_truth);
  EXPECT_EQ(o.path.type, DronePathType::kSquare);
}

TEST(DroneFlightScenario, BadValuesNameFileAndLine) {
  // The flight section starts on line 14, its second key is on line 16.
  EXPECT_THAT(Message(Scenario("  estimator: slam\n  altitude_m: .nan\n")),
              HasSubstr("f.yaml:16: 'altitude_m' must be a finite number"));
  EXPECT_THAT(Message(Scenario("  estimator: slam\n  path: {type: square, side_m: .inf}\n")),
              HasSubstr("f.yaml:16: 'side_m' must be a finite number"));
  EXPECT_THAT(Message(Scenario("  estimator: slam\n  init: {sideways_m: nan}\n")),
              HasSubstr("'sideways_m' must be a finite number"));
  EXPECT_THAT(Message(Scenario("  estimator: slam\n  altitude_m: -1\n")),
              HasSubstr("f.yaml:16: 'altitude_m' must be > 0"));
  EXPECT_THAT(Message(Scenario("  estimator: slam\n  plan: D\n")),
              HasSubstr("unknown plan 'D'; known: A, B, C"));
  EXPECT_THAT(Message(Scenario("  estimator: slam\n  path: {type: figure8}\n")),
              HasSubstr("unknown path type 'figure8'"));
  EXPECT_THAT(Message(Scenario("  estimator: slam\n  controller_input: gps\n")),
              HasSubstr("unknown controller_input 'gps'"));
  EXPECT_THAT(Message(Scenario("  estimator: slam\n  spead: 1\n")),
              HasSubstr("f.yaml:16: unknown key 'spead' in flight"));
  EXPECT_THAT(Message(Scenario("  estimator: slam\n  events:\n    - {type: wind, start_s: 1}\n")),
              HasSubstr("unknown event type 'wind'"));
  EXPECT_THAT(Message(Scenario("  estimator: slam\n  init: {hold_s: 0.5, snapshot_s: 1.0}\n")),
              HasSubstr("f.yaml:16:"));  // a Check() failure at the init map
  EXPECT_THAT(Message(Scenario("  mission: {type: square}\n")),
              HasSubstr("needs `estimator: slam`"));
  EXPECT_THAT(Message("flight: [1, 2\n"), HasSubstr("f.yaml:"));  // broken YAML
}

TEST(DroneFlightScenario, DispatchByEstimatorKey) {
  const auto slam = mavis::testing::WriteTestFile("slam.yaml", Scenario("  estimator: slam\n"));
  const auto flow = mavis::testing::WriteTestFile(
      "flow.yaml", Scenario("  mission: {type: square}\n", "ultralight_50g"));
  EXPECT_TRUE(IsDroneFlightScenario(slam));
  EXPECT_FALSE(IsDroneFlightScenario(flow));
  EXPECT_FALSE(IsDroneFlightScenario(mavis::testing::TestTempDir() / "missing.yaml"));
  const DroneFlightScenario s = LoadDroneFlightScenario(slam);
  EXPECT_EQ(s.scenario.world.vehicles.at(0).quadrotor.name, "ardrone2");
}

TEST(DroneFlightScenario, UnknownPresetIsAnInputError) {
  const auto path =
      mavis::testing::WriteTestFile("bad_preset.yaml", Scenario("  estimator: slam\n", "ardrone9"));
  try {
    LoadDroneFlightScenario(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("ardrone9"));
    EXPECT_GT(e.line(), 0);
  }
}

TEST(DroneFlightScenario, RunChecksTheVehicleBeforeFlying) {
  // Without navdata the EKF has no metric input: refused before any world is built.
  const auto no_navdata = mavis::testing::WriteTestFile(
      "no_navdata.yaml", Scenario("  estimator: slam\n", "ardrone2", "imu: {rate_hz: 200}"));
  const DroneFlightScenario s = LoadDroneFlightScenario(no_navdata);
  EXPECT_THROW(RunDroneFlight(s.scenario, s.flight), InvalidOptions);
  DroneFlightOptions bad = s.flight;
  bad.vehicle = "mav7";
  EXPECT_THROW(RunDroneFlight(s.scenario, bad), InvalidOptions);
  bad = s.flight;
  bad.control_rate_hz = 0.0;
  EXPECT_THROW(RunDroneFlight(s.scenario, bad), InvalidOptions);
}

}  // namespace
}  // namespace mavis::pipelines
