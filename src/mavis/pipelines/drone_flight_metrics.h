#pragma once

// What a toy-drone SLAM flight (drone_flight.h) achieved, against the thesis ch. 4 targets:
// tracking of the reference by the true vehicle, the estimate's error, the monocular scale
// against the truth, the SLAM's states, the clearance to the scene and the cost of every stage.
// The run folder (WriteDroneFlightRun) holds these in metrics.json next to the trajectories.

#include <filesystem>
#include <string>

#include "mavis/pipelines/drone_flight.h"

namespace mavis::pipelines {

struct DroneFlightMetrics {
  std::string scenario;
  std::string path_type;
  std::string plan;
  bool controller_on_truth = false;
  bool completed = false;  // path flown to its end and landed, no abort
  bool path_complete = false;
  bool landed = false;
  bool init_failed = false;
  bool aborted = false;
  std::string abort_reason;
  double simulated_s = 0.0;
  double path_duration_s = 0.0;
  // Distance of the true position to the reference at the same tick, during the path phase.
  double path_rms_m = 0.0;
  double path_max_m = 0.0;
  double path_rms_xy_m = 0.0;
  // Estimate minus truth during the path phase.
  double estimate_rms_m = 0.0;
  double estimate_max_m = 0.0;
  // Position NEES (3 dof, the EKF's diagonal position covariance) averaged over the path.
  double mean_position_nees = 0.0;
  // Scale (metres per map unit): the truth is the Sim(3) fit of every tracked SLAM body position
  // up to the landing to the true positions; errors are relative (estimate / truth - 1).
  // final_scale and the time to 2 % look at the flight up to the landing (the scale the path is
  // flown with).
  double true_scale = 0.0;
  double ml_scale = 0.0;
  double ml_scale_error = 0.0;
  double final_scale = 0.0;
  double final_scale_error = 0.0;
  double max_scale_error_after_2pct = 0.0;  // after time_to_scale_2pct_s
  // From the manoeuvre's start until the scale is within 2 % and stays there (< 0: never).
  double time_to_scale_2pct_s = -1.0;
  // From the scale's initialisation (the end of the manoeuvre) until it is within 2 % for good.
  double time_to_scale_2pct_after_init_s = -1.0;
  double manoeuvre_s = 0.0;   // manoeuvre start to path start
  double slam_init_s = -1.0;  // manoeuvre start to the first tracked frame
  int scale_pairs = 0;
  int scale_pairs_rejected = 0;
  // SLAM
  int frames_processed = 0;
  int frames_tracked = 0;
  int frames_lost = 0;
  int relocalisations = 0;
  // After each camera blackout: end of the blackout to the next tracked frame (< 0: never).
  double relocalised_after_blackout_s = -1.0;
  double min_clearance_m = -1.0;
  // Cost (wall time, ms)
  double world_ms_per_tick = 0.0;
  double slam_ms_per_frame = 0.0;
  double slam_ms_max = 0.0;
  double ekf_ms_per_tick = 0.0;
  double control_ms_per_tick = 0.0;
  double wall_time_s = 0.0;
};

DroneFlightMetrics ComputeDroneFlightMetrics(const DroneFlightResult& result,
                                             const DroneFlightOptions& options);
std::string DroneFlightMetricsJson(const DroneFlightMetrics& metrics);
std::string FormatDroneFlightSummary(const DroneFlightMetrics& metrics);

// reference.tum, estimate.tum, groundtruth.tum, scale.csv, flight.csv, frames.csv, timing.csv,
// metrics.json and a copy of the scenario (when scenario_file is not empty).
void WriteDroneFlightRun(const std::filesystem::path& out, const DroneFlightResult& result,
                         const DroneFlightMetrics& metrics,
                         const std::filesystem::path& scenario_file);

}  // namespace mavis::pipelines
