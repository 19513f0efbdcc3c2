#pragma once

// RunVoOnDataset: the ch. 3 estimator (FlowNavigator: AHRS + downward optical-flow VO + KF)
// open-loop on a recorded EuRoC-format dataset with a downward camera, imu0 and sonar0 (e.g. one
// written by `mavis sim scenarios/floor_lawnmower.yaml --out DIR`), played in time order by
// io::SensorPlayer. The estimate (T_world_body at every processed frame) starts at the ground
// truth's pose at the first IMU sample when the dataset has one (so the two share a frame and
// need no alignment); without ground truth at the origin, yaw 0, at the first sonar height.
// With ground truth the result carries metrics against it (velocity RMSE, drift, ATE).

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "mavis/geometry/trajectory.h"
#include "mavis/io/sensor_player.h"
#include "mavis/pipelines/vo_flight.h"

namespace mavis::pipelines {

struct VoDatasetRunOptions {
  std::string camera;  // camera folder; empty: the first camera
  std::string sonar;   // range folder; empty: the first one (a dataset without one is an error)
  FlowNavigatorOptions navigator;
  double start_offset_s = 0.0;  // seconds after the dataset's first stamp
  double duration_s = 0.0;      // <= 0: to the end
  bool start_at_ground_truth = true;

  void Check() const;
};

struct VoDatasetMetrics {
  bool has_ground_truth = false;
  double duration_s = 0.0;
  double distance_m = 0.0;            // true horizontal path length
  double velocity_rmse_mps = 0.0;     // filter, horizontal, at the estimate stamps
  double vo_velocity_rmse_mps = 0.0;  // raw VO, horizontal, against the true mean velocity
  double final_position_error_m = 0.0;
  double drift_percent = 0.0;
  double ate_rmse_m = 0.0;      // no alignment
  double ate_se3_rmse_m = 0.0;  // SE(3)-aligned
  double ahrs_tilt_rms_deg = 0.0;
};

struct VoDatasetRunResult {
  std::filesystem::path dataset;
  std::string camera;
  std::string sonar;
  Trajectory estimate;      // T_world_body after every processed frame
  Trajectory ground_truth;  // the dataset's, when it has one
  std::vector<NavigatorFrame> frames;
  NavigatorCounts counts;
  VoDatasetMetrics metrics;
  Timestamp start_ns = 0;
  double wall_time_s = 0.0;
  double frames_per_s = 0.0;  // camera frames per wall second (reading images included)
};

using DatasetProgress = std::function<void(Timestamp done_ns, Timestamp total_ns)>;

// Throws InputError for an unreadable dataset or one without the streams named above,
// InvalidOptions for bad options.
VoDatasetRunResult RunVoOnDataset(const std::filesystem::path& dataset,
                                  const VoDatasetRunOptions& options = {},
                                  const DatasetProgress& progress = {});

std::string VoDatasetMetricsJson(const VoDatasetRunResult& result);

// estimate.tum, groundtruth.tum (when there is one), frames.csv, timing.csv, metrics.json.
void WriteVoDatasetRun(const std::filesystem::path& out, const VoDatasetRunResult& result);

}  // namespace mavis::pipelines
