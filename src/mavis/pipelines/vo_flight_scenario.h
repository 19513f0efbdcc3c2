#pragma once

// The `flight:` section of a scenario file: what a closed-loop VO flight (vo_flight.h) does with
// the scenario's vehicle. The simulator's loader accepts and ignores this section; this one
// checks every key like the simulator's loaders: unknown keys, wrong types and bad values throw
// InputError naming file:line. Every key is optional (defaults: VoFlightOptions and the options
// of the estimators); the format:
//
//   flight:
//     vehicle: mav0              # default: the first vehicle
//     camera: cam0               # default: its first camera
//     control_rate_hz: 100
//     settle_s: 0                # hover/tracking metrics start here
//     stop_after_complete_s: 2   # end after the mission is done (default: the whole duration)
//     failsafe_after_coasting_s: 1.5   # held level after this long without VO (0: never)
//     abort_distance_m: 20
//     mission:
//       type: square             # hover | square | lawnmower | waypoints
//       position: [0, 0]         # hover point, square centre or lawnmower corner (x, y)
//       altitude_m: 1.0
//       side_m: 1.0              # square
//       laps: 1
//       length_m: 2.0            # lawnmower: lanes along x, spread over width_m along y
//       width_m: 1.0
//       lane_spacing_m: 0.5
//       points: [[0, 0, 1], [1, 0, 1]]   # waypoints (world x, y, z)
//       speed_mps: 0.5
//       yaw_deg: 0
//       acceptance_radius_m: 0.1
//       hold_time_s: 0.5
//     events:
//       - {type: camera_blackout, start_s: 10, duration_s: 1}   # frames dropped
//     vo: {max_features: 100, min_distance_px: 6, klt_window_px: 15, klt_levels: 3,
//          method: planar_points, ransac_threshold_px: 1.0, residual_threshold_px: 1.0,
//          min_tracks: 12, min_inliers: 10, min_inlier_ratio: 0.4, max_frame_gap_s: 0.5,
//          good_num_inliers: 40, sonar_step_threshold_m: 0.1, sonar_max_hold_s: 0.5, seed: 1}
//     kf: {accel_noise_psd: 0.02, vertical_accel_noise_psd: 0.005, estimate_accel_bias: true,
//          bias_random_walk_psd: 1e-3, min_velocity_quality: 0.1, sonar_sigma_m: 0.015,
//          velocity_sigma_scale: 1.0, min_velocity_sigma_mps: 0.01, vo_vertical_velocity: false,
//          rebase_after_rejections: 3}
//     ahrs: {kp_rad_s: 0.5, ki_rad_s2: 0.02, acceleration_from_filter: true}
//     controller: {position_gain_xy: 1.2, position_gain_z: 1.5, velocity_kp_xy: 3.0,
//                  velocity_ki_xy: 0.3, velocity_kd_xy: 0.0, velocity_kp_z: 4.0,
//                  velocity_ki_z: 2.0, max_tilt_deg: 17, max_climb_rate_mps: 0.8,
//                  max_descent_rate_mps: 0.6}
//     sequencer: {max_acceptance_speed_mps: 0.3}
//
// The mission's speed_mps is the position loop's horizontal speed limit.

#include <filesystem>
#include <string>

#include "mavis/pipelines/sim_export.h"
#include "mavis/pipelines/vo_flight.h"
#include "mavis/sim/scenario.h"

namespace mavis::pipelines {

struct FlightScenario {
  sim::Scenario scenario;
  VoFlightOptions flight;
};

// Reads the scenario (with the overrides, as `mavis sim` does) and its flight section. Throws
// InputError(path, line, ...) for any problem of the file.
FlightScenario LoadFlightScenario(const std::filesystem::path& path,
                                  const ScenarioOverrides& overrides = {});

// The flight section of a scenario's text (defaults when it has none); `path` names the text in
// messages.
VoFlightOptions ParseFlightSection(const std::string& text, const std::filesystem::path& path);

}  // namespace mavis::pipelines
