#pragma once

// FlightMetrics: how well a closed-loop VO flight (vo_flight.h) went, against the World's truth:
//
//  - velocity_rmse_mps: horizontal |v_est - v_true| of the filter at the control ticks (what the
//    controller flew on); vo_velocity_rmse_mps: the raw VO velocities against the true mean
//    velocity over each frame interval (from the ground-truth positions).
//  - drift: horizontal |p_est - p_true| at the end, in % of the true horizontal path length.
//  - hover (hover missions): RMS and max of |p_true - p_ref| (3D and horizontal) from settle_s.
//  - waypoints: for each waypoint the sequencer declared reached (on the estimate), the true
//    distance to it at that moment, and the closest the true path came.
//  - ATE of the estimate against the ground truth (eval::ComputeAte): in the world frame as
//    flown (no alignment: the filter starts at the known pose) and after an SE(3) alignment.
//  - AHRS: roll/pitch error RMS and max (deg), yaw error at the end.
//  - camera blackouts: growth of the horizontal position error over each window.
//  - stability: largest true tilt, lowest true altitude above the start floor, and the largest
//    |z_true - z_ref| after settle_s; VO status counts; per-frame timings.
// Units: m, m/s, degrees where named _deg, milliseconds where named _ms.

#include <map>
#include <string>
#include <vector>

#include "mavis/pipelines/vo_flight.h"

namespace mavis::pipelines {

struct WaypointError {
  int index = 0;
  bool reached = false;
  double t_s = 0.0;               // since the start, when reached
  double true_error_m = 0.0;      // |p_true - waypoint| when reached
  double estimate_error_m = 0.0;  // |p_est - waypoint| when reached (what the sequencer saw)
  double closest_m = 0.0;         // min over the flight of |p_true - waypoint|
};

struct TimingStats {
  double mean_ms = 0.0;
  double p95_ms = 0.0;
  double max_ms = 0.0;
};

struct FlightMetrics {
  std::string scenario;
  std::string mission;
  double duration_s = 0.0;
  double distance_m = 0.0;  // true horizontal path length
  bool mission_complete = false;
  bool aborted = false;
  std::string abort_reason;

  double velocity_rmse_mps = 0.0;
  double velocity_rmse_3d_mps = 0.0;
  double vo_velocity_rmse_mps = 0.0;  // horizontal, frames with a velocity
  int vo_velocity_count = 0;
  double final_position_error_m = 0.0;  // horizontal
  double max_position_error_m = 0.0;    // horizontal, over the flight
  double drift_percent = 0.0;           // final error / distance (0 when distance is 0)
  double final_altitude_error_m = 0.0;  // |z_est - z_true|

  bool has_hover = false;
  double hover_rms_m = 0.0;
  double hover_rms_xy_m = 0.0;
  double hover_max_m = 0.0;

  double tracking_rms_m = 0.0;        // |p_true - p_ref| from settle_s (includes the transits)
  double max_altitude_error_m = 0.0;  // |z_true - z_ref| from settle_s
  double max_tilt_deg = 0.0;
  double min_altitude_m = 0.0;
  double coasting_s = 0.0;  // control ticks with the filter coasting (no VO velocity)
  double failsafe_s = 0.0;  // ... and held level by the failsafe

  std::vector<WaypointError> waypoints;
  int num_waypoints_reached = 0;
  double max_waypoint_error_m = 0.0;  // over the reached ones

  bool ate_ok = false;
  double ate_rmse_m = 0.0;      // no alignment
  double ate_se3_rmse_m = 0.0;  // SE(3)-aligned
  double ate_rotation_rmse_deg = 0.0;

  double ahrs_tilt_rms_deg = 0.0;
  double ahrs_tilt_max_deg = 0.0;
  double ahrs_final_yaw_error_deg = 0.0;

  std::vector<double> blackout_drift_m;  // per window: error at its end minus at its start
  double max_blackout_drift_m = 0.0;

  std::map<std::string, int> vo_status;
  std::map<std::string, int> velocity_updates;
  std::map<std::string, int> sonar_updates;
  int frames = 0;
  int frames_dropped = 0;
  int floor_rebases = 0;

  TimingStats vo_timing;
  TimingStats kf_timing;
  TimingStats controller_timing;
  double simulated_s_per_wall_s = 0.0;
  double wall_time_s = 0.0;
};

struct FlightMetricsOptions {
  double settle_s = 0.0;  // hover, tracking and altitude errors start here
  // Blackout windows (to measure the drift over them); empty for none.
  std::vector<TimeWindow> camera_blackouts = {};
  std::string mission = "hover";
};

FlightMetrics ComputeFlightMetrics(const VoFlightResult& result,
                                   const FlightMetricsOptions& options);

// The metrics as pretty-printed JSON (metrics.json of the run folder).
std::string FlightMetricsJson(const FlightMetrics& metrics);

// A few lines for a terminal: the targets of thesis ch. 3 and the measured numbers.
std::string FormatFlightSummary(const FlightMetrics& metrics);

}  // namespace mavis::pipelines
