#pragma once

// RunSlamOnDataset: the monocular keyframe SLAM (slam::SlamSystem) on a recorded image sequence
// (slam_dataset.h: EuRoC/ASL or KITTI odometry layout), frames fed in time order. Optionally
// with windows of black frames injected (the camera blackout of thesis ch. 4: each image in a
// window is replaced by a black one of the same size), a map loaded before the first frame
// (relocalisation into a saved map) and the map saved after the last.
//
// Everything the system reports is kept per frame (state, reason, health, stage timings), with
// the keyframes and map points at the end. With ground truth (T_world_cam of the camera) the
// result carries the errors after a Sim(3) alignment of the map frame to the world (the
// monocular map has no metric scale): ATE RMSE as a share of the true path length, RPE over
// one second, for the per-frame (causal) trajectory and for the keyframes (after local BA).
//
// Frames: trajectories are T_map_cam (TUM files say so); ground truth T_world_cam; the
// alignment S_world_map. Times in the metrics are seconds since the first image.

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mavis/eval/ate.h"
#include "mavis/eval/rpe.h"
#include "mavis/geometry/sim3.h"
#include "mavis/geometry/trajectory.h"
#include "mavis/pipelines/slam_dataset.h"
#include "mavis/slam/slam_system.h"

namespace mavis::pipelines {

struct BlackFrames {
  double start_s = 0.0;     // seconds after the first image
  double duration_s = 0.0;  // > 0
  bool Contains(double t_s) const { return t_s >= start_s && t_s < start_s + duration_s; }
};

// "T0:DURATION" in seconds, e.g. "8:1"; throws InvalidOptions naming the text otherwise.
BlackFrames ParseBlackFrames(const std::string& text);

struct SlamRunOptions {
  SlamDatasetOptions dataset;
  slam::SlamOptions slam;
  std::vector<BlackFrames> black_frames;
  std::filesystem::path load_map;  // empty: start with no map
  std::filesystem::path save_map;  // empty: do not save
  double start_offset_s = 0.0;     // seconds after the first image
  double duration_s = 0.0;         // <= 0: to the end
  // The camera counts as moving from the first frame whose true pose differs from the first
  // frame's by more than this (initialisation time is measured from there).
  double motion_translation_m = 0.02;
  double motion_rotation_deg = 2.0;
  double rpe_delta_s = 1.0;  // RPE pair spacing (rounded to frames)

  void Check() const;  // InvalidOptions naming the field
};

// What happened after one blackout window (seconds since the first image).
struct BlackoutRecovery {
  BlackFrames window;
  bool lost = false;         // some frame in or right after the window was kLost
  bool recovered = false;    // tracking again (kRelocalised or kTracking) after the window
  double recovery_s = -1.0;  // first tracked frame after the window's end, minus its end
  bool relocalised = false;  // the recovery frame was kRelocalised
};

struct StageStats {
  double median_ms = 0.0;
  double p90_ms = 0.0;
  double max_ms = 0.0;
  double mean_ms = 0.0;
};

struct SlamTrajectoryErrors {
  bool ok = false;
  std::string reason;  // when !ok
  int num_poses = 0;
  double ate_rmse_m = 0.0;     // after Sim(3) alignment, metres of the world
  double path_length_m = 0.0;  // true path between the first and the last estimated pose
  double ate_percent = 0.0;    // of path_length_m
  double ate_rotation_rmse_deg = 0.0;
  double scale = 0.0;                   // of S_world_map
  double rpe_translation_rmse_m = 0.0;  // per rpe_delta_s, after the same alignment
  double rpe_rotation_rmse_deg = 0.0;
  Sim3d S_world_map;
};

struct SlamRunMetrics {
  int num_frames = 0;
  int num_black_frames = 0;
  std::map<std::string, int> states;  // frames per TrackingState name
  int num_pose_frames = 0;            // frames with a pose
  bool initialised = false;
  double init_s = -1.0;          // first frame with a pose (seconds since the first image)
  double motion_start_s = -1.0;  // with ground truth: first frame the camera moved
  double init_after_motion_s = -1.0;
  bool tracked_to_end = false;  // the last frame has a pose
  int num_lost_frames = 0;      // kLost, black frames included
  int num_relocalisations = 0;  // kRelocalised frames
  // Maps the run built: more than one when a lost map was given up and a new one started.
  // frames.tum and the errors then cover the last map only (the other maps' poses are in
  // other frames); last_map_start_s says from when.
  int num_maps = 0;
  double last_map_start_s = -1.0;
  std::string last_reason;  // of the last frame without a pose, e.g. why it cannot initialise
  int num_keyframes = 0;
  int num_map_points = 0;

  bool has_ground_truth = false;
  double path_length_m = 0.0;  // true camera path over the frames run
  double duration_s = 0.0;
  int rpe_delta_frames = 1;        // options.rpe_delta_s in frames
  SlamTrajectoryErrors frames;     // per-frame (causal) poses
  SlamTrajectoryErrors keyframes;  // keyframe poses at the end

  std::vector<BlackoutRecovery> blackouts;

  std::map<std::string, StageStats> timings;  // per stage, over the frames that ran it
  double mean_health_inliers = 0.0;
  double mean_reprojection_rms_px = 0.0;
  double wall_time_s = 0.0;
  double frames_per_s = 0.0;
  double flush_s = 0.0;  // waiting for the mapping thread at the end
};

struct SlamRunResult {
  std::filesystem::path dataset;
  SlamDatasetFormat format = SlamDatasetFormat::kEuroc;
  std::string camera;
  bool mapping_thread = true;
  Timestamp start_ns = 0;  // the first image's stamp
  std::vector<slam::FrameResult> frames;
  std::vector<bool> black;  // per frame: replaced by a black image
  std::vector<slam::KeyframeInfo> keyframes;
  std::vector<slam::MapPointInfo> map_points;
  Trajectory frame_trajectory;     // T_map_cam of the frames with a pose
  Trajectory keyframe_trajectory;  // T_map_cam of the keyframes at the end
  Trajectory ground_truth;         // T_world_cam at the frame stamps (when the dataset has it)
  std::string ground_truth_source;
  std::vector<std::string> notes;
  SlamRunMetrics metrics;
};

using SlamProgress = std::function<void(Timestamp done_ns, Timestamp total_ns)>;

// Throws InputError for a bad dataset (naming file:line: an image that does not decode or has
// the wrong size, stamps out of order, no such camera) or map file, InvalidOptions for bad
// options.
SlamRunResult RunSlamOnDataset(const std::filesystem::path& dataset,
                               const SlamRunOptions& options = {},
                               const SlamProgress& progress = {});

// The errors of `estimate` (T_map_cam) against `ground_truth` (T_world_cam, same stamps or a
// superset) after a Sim(3) alignment fitted on them, or with the given alignment; the ATE share
// is of the true path between the estimate's first and last pose.
SlamTrajectoryErrors ComputeSlamErrors(const Trajectory& ground_truth, const Trajectory& estimate,
                                       int rpe_delta_frames,
                                       const std::optional<Sim3d>& S_world_map = std::nullopt);

// Length of the position path of a trajectory, metres.
double PathLength(const Trajectory& trajectory);

std::string SlamMetricsJson(const SlamRunResult& result);
// A few lines for a terminal: the targets and the measured numbers.
std::string FormatSlamSummary(const SlamRunResult& result);

// The run folder:
//   frames.tum      T_map_cam of every frame with a pose (TUM: s, x y z qx qy qz qw)
//   keyframes.tum   T_map_cam of the keyframes at the end
//   groundtruth.tum T_world_cam at the frame stamps (datasets with ground truth)
//   map.ply         map points (map frame) coloured by age (blue: oldest .. red: newest) or by
//                   uncertainty; fields age_s, sigma_m, observations, grey
//   health.csv      per frame: t, state, reason, tracks, mapped, inliers, ratio, rms, kfs, points
//   timings.csv     per frame, per stage, ms
//   metrics.json    SlamMetricsJson
enum class MapColouring { kAge, kUncertainty };
MapColouring ParseMapColouring(const std::string& name);  // "age", "uncertainty"

void WriteSlamRun(const std::filesystem::path& out, const SlamRunResult& result,
                  MapColouring colouring = MapColouring::kAge);

}  // namespace mavis::pipelines
