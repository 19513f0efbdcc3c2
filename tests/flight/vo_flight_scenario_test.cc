// The flight: section of scenario files (pipelines/vo_flight_scenario.h): defaults, every
// group of keys, and errors that name file:line.

#include "mavis/pipelines/vo_flight_scenario.h"

#include <cmath>
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

VoFlightOptions Parse(const std::string& text) { return ParseFlightSection(text, "flight.yaml"); }

TEST(FlightSection, AbsentGivesDefaults) {
  const VoFlightOptions o = Parse("name: x\nduration_s: 5\n");
  EXPECT_EQ(o.mission.type, MissionType::kHover);
  EXPECT_DOUBLE_EQ(o.mission.altitude_m, 1.0);
  EXPECT_DOUBLE_EQ(o.control_rate_hz, 100.0);
  EXPECT_LT(o.stop_after_complete_s, 0.0);
  EXPECT_TRUE(o.camera_blackouts.empty());
}

TEST(FlightSection, ReadsEveryGroup) {
  const VoFlightOptions o = Parse(R"(
flight:
  vehicle: mav1
  camera: cam2
  control_rate_hz: 50
  settle_s: 2
  stop_after_complete_s: 1.5
  mission: {type: square, position: [1, 2], altitude_m: 0.8, side_m: 2, laps: 2,
            speed_mps: 0.4, yaw_deg: 90, acceptance_radius_m: 0.05, hold_time_s: 1}
  events:
    - {type: camera_blackout, start_s: 10, duration_s: 1}
    - {type: camera_blackout, start_s: 20, duration_s: 0.5}
  vo: {max_features: 80, method: differential_flow, min_inliers: 8, seed: 3}
  kf: {accel_noise_psd: 0.5, estimate_accel_bias: false, velocity_sigma_scale: 2}
  ahrs: {kp_rad_s: 1.5, acceleration_from_filter: false}
  controller: {position_gain_xy: 0.8, max_tilt_deg: 10}
  sequencer: {max_acceptance_speed_mps: 0.2}
)");
  EXPECT_EQ(o.vehicle, "mav1");
  EXPECT_EQ(o.camera, "cam2");
  EXPECT_DOUBLE_EQ(o.control_rate_hz, 50.0);
  EXPECT_DOUBLE_EQ(o.settle_s, 2.0);
  EXPECT_DOUBLE_EQ(o.stop_after_complete_s, 1.5);
  EXPECT_EQ(o.mission.type, MissionType::kSquare);
  EXPECT_DOUBLE_EQ(o.mission.position_xy.x(), 1.0);
  EXPECT_DOUBLE_EQ(o.mission.position_xy.y(), 2.0);
  EXPECT_DOUBLE_EQ(o.mission.altitude_m, 0.8);
  EXPECT_EQ(o.mission.laps, 2);
  EXPECT_NEAR(o.mission.yaw_rad, M_PI / 2, 1e-12);
  ASSERT_EQ(o.camera_blackouts.size(), 2u);
  EXPECT_DOUBLE_EQ(o.camera_blackouts[1].start_s, 20.0);
  EXPECT_DOUBLE_EQ(o.camera_blackouts[1].duration_s, 0.5);
  EXPECT_EQ(o.navigator.vo.tracker.detector.max_features, 80);
  EXPECT_EQ(o.navigator.vo.method, vo::FlowMethod::kDifferentialFlow);
  EXPECT_EQ(o.navigator.vo.seed, 3u);
  EXPECT_DOUBLE_EQ(o.navigator.kf.horizontal.accel_noise_psd, 0.5);
  EXPECT_FALSE(o.navigator.kf.horizontal.estimate_accel_bias);
  EXPECT_DOUBLE_EQ(o.navigator.velocity_sigma_scale, 2.0);
  EXPECT_DOUBLE_EQ(o.navigator.ahrs.kp_rad_s, 1.5);
  EXPECT_FALSE(o.navigator.ahrs_acceleration_from_filter);
  EXPECT_DOUBLE_EQ(o.controller.position_gain_xy, 0.8);
  EXPECT_NEAR(o.controller.max_tilt_rad, 10.0 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(o.sequencer.max_acceptance_speed_mps, 0.2);

  // Square of side 2 around (1, 2), two laps and back to the start: 9 corners at 0.8 m.
  const std::vector<control::Waypoint> w = o.mission.Waypoints(30.0);
  ASSERT_EQ(w.size(), 9u);
  EXPECT_DOUBLE_EQ(w[0].p_world.x(), 0.0);
  EXPECT_DOUBLE_EQ(w[0].p_world.y(), 1.0);
  EXPECT_DOUBLE_EQ(w[0].p_world.z(), 0.8);
  EXPECT_DOUBLE_EQ(w[2].p_world.x(), 2.0);
  EXPECT_DOUBLE_EQ(w[2].p_world.y(), 3.0);
  EXPECT_DOUBLE_EQ(w[0].acceptance_radius_m, 0.05);
}

TEST(FlightSection, MissionsMakeTheirWaypoints) {
  const VoFlightOptions hover =
      Parse("flight:\n  mission: {type: hover, position: [0.5, -1], altitude_m: 1.2}\n");
  const std::vector<control::Waypoint> h = hover.mission.Waypoints(60.0);
  ASSERT_EQ(h.size(), 1u);
  EXPECT_DOUBLE_EQ(h[0].hold_time_s, 60.0);  // held for the whole flight
  EXPECT_DOUBLE_EQ(h[0].p_world.z(), 1.2);

  const VoFlightOptions mower = Parse(
      "flight:\n  mission: {type: lawnmower, position: [-1, -1], length_m: 3, width_m: 2,\n"
      "            lane_spacing_m: 0.5}\n");
  const std::vector<control::Waypoint> m = mower.mission.Waypoints(60.0);
  ASSERT_EQ(m.size(), 10u);  // five lanes, two ends each
  EXPECT_DOUBLE_EQ(m[1].p_world.x(), 2.0);
  EXPECT_DOUBLE_EQ(m[9].p_world.y(), 1.0);

  const VoFlightOptions points =
      Parse("flight:\n  mission: {type: waypoints, points: [[1, 0, 1], [2, 0, 0.5]]}\n");
  const std::vector<control::Waypoint> p = points.mission.Waypoints(10.0);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[1].p_world.z(), 0.5);
}

TEST(FlightSection, UnknownKeyNamesFileAndLine) {
  EXPECT_THAT([] { Parse("name: x\nflight:\n  mission: {type: hover}\n  speed: 3\n"); },
              ThrowsMessage<InputError>(
                  AllOf(HasSubstr("flight.yaml:4"), HasSubstr("unknown key 'speed'"))));
  EXPECT_THAT(
      [] { Parse("flight:\n  vo:\n    max_feature: 3\n"); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("flight.yaml:3"), HasSubstr("max_feature"))));
}

TEST(FlightSection, BadValuesNameTheirLine) {
  EXPECT_THAT([] { Parse("flight:\n  mission:\n    type: circle\n"); },
              ThrowsMessage<InputError>(
                  AllOf(HasSubstr("flight.yaml:3"), HasSubstr("unknown mission type 'circle'"))));
  EXPECT_THAT([] { Parse("flight:\n  mission:\n    type: square\n    side_m: -1\n"); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("flight.yaml:4"), HasSubstr("side_m"))));
  EXPECT_THAT(
      [] { Parse("flight:\n  mission:\n    position: [1, 2, 3]\n"); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("flight.yaml:3"), HasSubstr("list of 2 numbers"))));
  EXPECT_THAT(
      [] { Parse("flight:\n  control_rate_hz: fast\n"); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("flight.yaml:2"), HasSubstr("finite number"))));
  EXPECT_THAT(
      [] { Parse("flight:\n  mission: {type: waypoints}\n"); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("flight.yaml:2"), HasSubstr("needs 'points'"))));
  EXPECT_THAT(
      [] { Parse("flight:\n  events:\n    - {type: camera_blackout, start_s: 1}\n"); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("flight.yaml:3"), HasSubstr("duration_s"))));
  EXPECT_THAT(
      [] {
        Parse(
            "flight:\n  events:\n    - {type: sonar_blackout, start_s: 1,"
            " duration_s: 1}\n");
      },
      ThrowsMessage<InputError>(HasSubstr("unknown event type 'sonar_blackout'")));
  // An option the estimator's own Check() refuses, reported at its map.
  EXPECT_THAT(
      [] { Parse("flight:\n  vo:\n    min_tracks: 2\n"); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("flight.yaml:3"), HasSubstr("min_tracks"))));
  EXPECT_THAT([] { Parse("flight: [1, 2\n"); },
              ThrowsMessage<InputError>(HasSubstr("flight.yaml")));
}

TEST(FlightSection, ShippedScenariosLoad) {
  for (const char* name : {"ultralight_hover", "ultralight_square", "ultralight_lawnmower",
                           "ultralight_blackout", "ultralight_floor_step"}) {
    const std::filesystem::path path =
        std::filesystem::path("scenarios") / (name + std::string(".yaml"));
    SCOPED_TRACE(path.string());
    const FlightScenario f = LoadFlightScenario(path);
    EXPECT_EQ(f.scenario.name, name);
    ASSERT_EQ(f.scenario.world.vehicles.size(), 1u);
    EXPECT_EQ(f.scenario.world.vehicles[0].reference, nullptr);  // flown by the pipeline
    EXPECT_FALSE(f.scenario.world.vehicles[0].sensors.cameras.empty());
    EXPECT_DOUBLE_EQ(f.flight.mission.speed_mps, 0.5);
  }
  const FlightScenario blackout = LoadFlightScenario("scenarios/ultralight_blackout.yaml");
  ASSERT_EQ(blackout.flight.camera_blackouts.size(), 1u);
  EXPECT_DOUBLE_EQ(blackout.flight.camera_blackouts[0].duration_s, 1.0);
}

TEST(FlightSection, LoadNamesAMissingFile) {
  EXPECT_THAT([] { LoadFlightScenario("scenarios/no_such_flight.yaml"); },
              ThrowsMessage<InputError>(HasSubstr("no_such_flight.yaml")));
}

}  // namespace
}  // namespace mavis::pipelines
