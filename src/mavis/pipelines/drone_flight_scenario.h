#pragma once

// The `flight:` section of a scenario for the toy-drone SLAM flight (drone_flight.h). It shares
// the section name with the optical-flow VO flight (vo_flight_scenario.h); `estimator: slam`
// selects this one (IsDroneFlightScenario). Every key but `estimator` is optional (defaults:
// DroneFlightOptions); unknown keys, wrong types, NaN/inf and bad values throw InputError naming
// file:line. The format:
//
//   flight:
//     estimator: slam            # monocular SLAM + drone EKF (the other value: flow, the default)
//     vehicle: mav0              # default: the first vehicle
//     camera: cam0               # default: its first camera
//     altitude_m: 1.2            # hover point and path height
//     control_rate_hz: 25
//     controller_input: estimate # or truth: the ground-truth bound
//     plan: C                    # delay handling of the EKF: A, B or C (drone_ekf.h)
//     abort_distance_m: 6
//     takeoff_speed_mps: 0.5
//     landing_speed_mps: 0.4
//     path: {type: square, center: [0, -0.5], side_m: 2, radius_m: 1, half_diagonal_m: 1,
//            laps: 1, hover_s: 60, speed_mps: 0.4, max_accel_mps2: 0.4, corner_radius_m: 0.3,
//            end_hold_s: 2}
//     init: {hover_s: 2, sideways_m: 0.5, vertical_m: 0.4, speed_mps: 0.3, hold_s: 1.5,
//            snapshot_s: 0.6, max_laps: 3, sigma_slam: 0.01, sigma_metric: 0.02, min_pairs: 5,
//            min_relative_sigma: 0.01}
//     ekf: {navdata_velocity_sigma_mps: 0.08, slam_position_sigma_m: 0.02,
//           slam_attitude_sigma_deg: 1.1, height_sigma_m: 0.03, accel_xy_psd: 0.3}
//     slam: {seed: 1}
//     events:
//       - {type: camera_blackout, start_s: 6, duration_s: 1}   # from the path's start
//
// `mavis fly` checks the vehicle's preset against the simulator's presets (the scenario loader
// does) and flies any quadrotor with a camera and navdata.

#include <filesystem>
#include <string>

#include "mavis/pipelines/drone_flight.h"
#include "mavis/pipelines/sim_export.h"
#include "mavis/sim/scenario.h"

namespace mavis::pipelines {

struct DroneFlightScenario {
  sim::Scenario scenario;
  DroneFlightOptions flight;
};

// True when the file's flight section says `estimator: slam`. A file that cannot be read or
// parsed is not an error here (false): the loader of either flight reports it.
bool IsDroneFlightScenario(const std::filesystem::path& path);

DroneFlightScenario LoadDroneFlightScenario(const std::filesystem::path& path,
                                            const ScenarioOverrides& overrides = {});
// The flight section of a scenario's text; `path` names the text in messages.
DroneFlightOptions ParseDroneFlightSection(const std::string& text,
                                           const std::filesystem::path& path);

}  // namespace mavis::pipelines
