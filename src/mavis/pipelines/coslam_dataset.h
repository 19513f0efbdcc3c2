#pragma once

// RunCoSlamOnDataset: collaborative SLAM (coslam::CoSlamSystem, thesis ch. 5) on a recorded
// multi-camera EuRoC/ASL dataset: one camera per vehicle folder of a `mavis sim` multi-vehicle
// export (mav0/cam0, mav1/cam0, ...), or several cameras of one vehicle (a stereo rig such as
// EuRoC's mav0/cam0 + mav0/cam1 mapping together).
//
//   DATASET/<mav>/<cam>/data.csv  ──► SlamDataset per camera (slam_dataset.h: io's EuRoC reader)
//        │ stamps per camera
//        ▼
//   SynchroniseFrames: one step per frame of the first camera that every other camera has a
//   frame for within the tolerance (mutual nearest stamps); the rest are dropped and counted
//        ▼
//   CoSlamSystem.ProcessImages(t, images)  ◄── SetKnownStartPoses (start poses, optional)
//        ▼
//   per step and camera: state, T_world_cam, health; the map, the dynamic points, timings
//
// Markers (optional): the AprilTag detections of every image with the camera's pose give the
// map's metric world frame (coslam/marker_frame.h); when it can be solved, the estimates and the
// map are moved into it at the end, so the metric errors are those of the marker frame.
//
// Start poses: with kGroundTruth each camera starts at its vehicle's ground truth at the first
// step (T_world_body * T_body_cam), or - a vehicle without ground truth - at its calibrated
// mount with the body at the identity (so that two cameras of one rig start at their
// calibrated baseline). The map is then metric when CoSlamSystem initialises at the first step
// (it puts the map into the known poses' frame there); later it is up to scale, and the metric
// errors say so. With kNone nothing is known: map frame and scale are the initialisation's.
//
// Errors against the ground truth (T_world_cam of each camera at the step stamps) through eval:
// without alignment (metric, valid only for a metric map) and after a Sim(3) alignment fitted
// per camera. For cameras of one vehicle the estimated distance between their centres per step
// is compared with the calibrated baseline (the rig check).
//
// Bad input (a dataset, mav folder or camera that does not exist, a malformed data.csv, an
// image that does not decode) is an InputError naming the file (and line); bad options are
// InvalidOptions. A camera that cannot be tracked, or a map that never initialises, is a result:
// the per-step reasons of CoSlamSystem are kept.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/coslam/co_slam_frame.h"
#include "mavis/coslam/co_slam_options.h"
#include "mavis/coslam/image_front_end.h"
#include "mavis/coslam/marker_frame.h"
#include "mavis/features/april_tag.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/trajectory.h"
#include "mavis/pipelines/slam_dataset.h"
#include "mavis/pipelines/slam_run.h"

namespace mavis::pipelines {

// One camera of the dataset: a vehicle folder and a camera folder in it.
struct CoSlamCameraRef {
  std::string mav_folder = "mav0";
  std::string camera = "cam0";
  std::string Label() const { return mav_folder + "/" + camera; }
};

// "mav0/cam0,mav1/cam0" (a bare "cam1" means mav0/cam1); throws InvalidOptions naming the item.
std::vector<CoSlamCameraRef> ParseCoSlamCameras(const std::string& text);

enum class CoSlamStartPoses { kGroundTruth, kNone };
CoSlamStartPoses ParseCoSlamStartPoses(const std::string& text);  // "groundtruth", "none"
const char* ToString(CoSlamStartPoses start_poses);

// Frame synchronisation across cameras. Step k holds frame index[k][c] of camera c; its stamp is
// the first camera's. A frame of camera c > 0 joins the step of the first camera's frame nearest
// to it when that frame is also the nearest to it of c's frames and the two are at most
// tolerance_ns apart; a step needs a frame of every camera.
struct FrameSync {
  std::vector<Timestamp> t_ns;
  std::vector<std::vector<int>> index;
  std::vector<int> dropped;              // per camera: frames in no step
  std::vector<Timestamp> max_offset_ns;  // per camera: largest |stamp - step stamp| used
};

// stamps[c] must increase strictly (the readers guarantee it); throws InvalidOptions for fewer
// than two cameras or a negative tolerance.
FrameSync SynchroniseFrames(const std::vector<std::vector<Timestamp>>& stamps,
                            Timestamp tolerance_ns);

struct CoSlamDatasetOptions {
  std::vector<CoSlamCameraRef> cameras;  // empty: cam0 of every mav folder (mav0, mav1, ...)
  CoSlamStartPoses start_poses = CoSlamStartPoses::kGroundTruth;
  // Hardware-synchronised rigs and the simulator's exports share stamps exactly; 5 ms is a
  // quarter of a 20 Hz period.
  double sync_tolerance_s = 0.005;
  double start_offset_s = 0.0;  // seconds after the first step
  double duration_s = 0.0;      // <= 0: to the end
  coslam::CoSlamOptions coslam = DefaultCoSlamOptions();
  coslam::ImageFrontEndOptions front_end;
  int rpe_delta_frames = 10;
  // Fiducial markers of known placement (marker_file.h): every image is searched for them and,
  // when their corners can be triangulated, the run's poses and map are put into the markers'
  // world frame at the end (S_world_map by scale + Kabsch, coslam/marker_frame.h). Empty: none.
  std::vector<coslam::KnownMarker> markers;
  coslam::MarkerFrameOptions marker_frame;
  features::AprilTagOptions april_tag;

  static coslam::CoSlamOptions DefaultCoSlamOptions();
  void Check() const;  // InvalidOptions naming the field
};

// One step as the run folder records it.
struct CoSlamDatasetStep {
  Timestamp t_ns = 0;
  bool initialised = false;
  std::string reason;
  std::vector<coslam::CameraResult> cameras;
  int num_groups = 0;
  int num_dynamic = 0;
  coslam::TargetEstimate target;
  coslam::MapCounts map;
  bool ba_ran = false;
  double ba_final_rms_px = 0.0;
  coslam::CoSlamTimings timings;
};

struct CoSlamCameraMetrics {
  std::string label;
  int num_steps = 0;
  int num_pose_steps = 0;             // steps with a valid pose
  std::map<std::string, int> states;  // steps per CameraState name
  double first_pose_s = -1.0;
  std::string last_reason;                // of the last step without a pose
  double mean_static_inliers = 0.0;       // over the steps with a pose
  double mean_reprojection_rms_px = 0.0;  // over the steps with a pose
  double path_length_m = 0.0;             // true path over the steps (with ground truth)
  SlamTrajectoryErrors metric;            // no alignment (metric map only)
  SlamTrajectoryErrors sim3;              // after a Sim(3) alignment of this camera's poses
};

// Two cameras of one vehicle: the estimated distance of their centres per step against the
// calibrated baseline (|t| of T_cam_a_cam_b). In a map up to scale the distance is compared
// after one scale, fitted as the median ratio calibrated / estimated.
struct RigPairMetrics {
  int camera_a = 0;
  int camera_b = 1;
  double calibrated_m = 0.0;
  int num_steps = 0;    // steps with both poses
  double scale = 1.0;   // applied to the estimate (1 for a metric map)
  double mean_m = 0.0;  // of the scaled estimated distance
  double rms_error_m = 0.0;
  double max_abs_error_m = 0.0;
  double relative_rotation_rms_deg = 0.0;  // of R_cam_a_cam_b against the calibration
  std::vector<double> distance_m;          // per such step (scaled)
};

// Depths (z in the camera) of the final static map points in front of a camera at its last pose.
struct DepthStats {
  int camera = 0;
  int num_points = 0;
  int num_behind = 0;
  double p10_m = 0.0;
  double median_m = 0.0;
  double p90_m = 0.0;
};

// The markers' world frame (with CoSlamDatasetOptions::markers).
struct MarkerFrameMetrics {
  bool used = false;              // markers were given
  std::map<int, int> detections;  // per marker id: images it was found in
  coslam::MarkerFrameResult result;
  bool applied = false;  // poses and map moved into the markers' frame
};

struct CoSlamDatasetMetrics {
  int num_cameras = 0;
  int num_steps = 0;
  std::vector<int> dropped_frames;  // per camera, by the synchronisation
  double sync_max_offset_s = 0.0;
  bool initialised = false;
  double init_s = -1.0;     // first initialised step, seconds after the first step
  bool metric_map = false;  // initialised at the first step from known start poses, or markers
  MarkerFrameMetrics markers;
  std::string init_reason;  // while not initialised: the last reason
  bool has_ground_truth = false;
  std::vector<CoSlamCameraMetrics> cameras;
  std::vector<RigPairMetrics> rig_pairs;
  std::vector<DepthStats> depths;
  int final_static = 0;
  int final_dynamic = 0;
  int final_uncertain = 0;
  int num_dynamic_observations = 0;  // certain dynamic points over all steps
  std::map<std::string, StageStats> timings;
  double wall_time_s = 0.0;
  double steps_per_s = 0.0;
};

struct CoSlamDatasetCamera {
  CoSlamCameraRef ref;
  SlamDataset dataset;            // images, camera model, T_body_cam, ground truth (T_world_cam)
  std::string start_pose_source;  // "groundtruth", "calibration (body at identity)", "none"
  std::optional<SE3d> T_world_cam_start;
  Trajectory estimate;      // T_world_cam (map frame) of the steps with a valid pose
  Trajectory ground_truth;  // T_world_cam at the step stamps (when the dataset has it)
};

struct CoSlamDatasetResult {
  std::filesystem::path dataset;
  std::vector<CoSlamDatasetCamera> cameras;
  FrameSync sync;
  Timestamp start_ns = 0;  // first step's stamp
  std::vector<CoSlamDatasetStep> steps;
  std::vector<coslam::MapPointSummary> map;     // at the end
  std::vector<Eigen::Vector3d> dynamic_points;  // every certain dynamic point, all steps
  std::vector<std::string> events;              // readable, with the time
  std::vector<std::string> notes;               // dataset oddities (dropped rows, ...)
  CoSlamDatasetMetrics metrics;
};

using CoSlamProgress = std::function<void(Timestamp done_ns, Timestamp total_ns)>;

// Throws as described at the top; CoSlamSystem's InputError for images it rejects.
CoSlamDatasetResult RunCoSlamOnDataset(const std::filesystem::path& dataset,
                                       const CoSlamDatasetOptions& options = {},
                                       const CoSlamProgress& progress = {});

std::string CoSlamDatasetMetricsJson(const CoSlamDatasetResult& result);
std::string FormatCoSlamDatasetSummary(const CoSlamDatasetResult& result);

// The run folder:
//   cam<i>_estimate.tum     T_world_cam of camera i at its steps with a pose (map frame)
//   cam<i>_groundtruth.tum  T_world_cam of camera i at the step stamps (with ground truth)
//   cameras.txt             i, label, start pose source
//   map.ply                 final map (static blue, uncertain grey, dynamic red) and every
//                           certain dynamic point of the run (red)
//   health.csv              per step and camera: state, reason, pose, features, inliers, rms
//   timing.csv              per step: CoSlamSystem's stage times, ms
//   rig.csv                 per step: the estimated distance of each rig pair (when there is one)
//   events.txt              initialisation, camera state changes, group events, dropped frames
//   metrics.json            CoSlamDatasetMetricsJson
void WriteCoSlamDatasetRun(const std::filesystem::path& out, const CoSlamDatasetResult& result);

}  // namespace mavis::pipelines
