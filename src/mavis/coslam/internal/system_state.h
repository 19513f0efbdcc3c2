#pragma once

// The state CoSlamSystem's stages share (mavis::coslam::internal; no other module includes it):
// per camera the current features, the track records (map-point association and the recent
// observations with the camera pose then), pose and state; the shared map; the frame records
// bundle adjustment works on. Each stage is a function over this state, in its own file.

#include <cstdint>
#include <deque>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/cameras/camera_model.h"
#include "mavis/coslam/camera_grouping.h"
#include "mavis/coslam/co_slam_frame.h"
#include "mavis/coslam/co_slam_options.h"
#include "mavis/coslam/dynamic_point_check.h"
#include "mavis/coslam/map_point_state.h"
#include "mavis/coslam/reprojection_check.h"
#include "mavis/coslam/target_estimator.h"
#include "mavis/geometry/bundle_adjustment.h"
#include "mavis/geometry/se3.h"

namespace mavis::coslam::internal {

struct TrackRecord {
  PointId point = kInvalidPointId;
  std::deque<TrackObservation> history;  // this camera's posed observations, oldest first
  int feature_index = -1;                // into the camera's current features; -1: not now
};

struct CameraSlot {
  std::shared_ptr<const CameraModel> model;
  double focal_px = 1.0;
  CameraState state = CameraState::kInitialising;
  std::string reason = "waiting for initialisation";

  bool has_data = false;  // at this step
  CameraFeatures features;
  std::vector<Eigen::Vector2d> xn;  // per feature, z = 1 plane (NaN: cannot unproject)
  std::vector<char> xn_ok;
  std::unordered_map<FeatureTrackId, TrackRecord> tracks;

  bool pose_valid = false;  // at this step
  SE3d T_world_cam;
  bool has_previous = false;
  SE3d T_world_cam_previous;  // at the last step with a pose
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  int failed_frames = 0;
  int frames_without_data = 0;
  std::optional<SE3d> start_pose;  // SetKnownStartPoses: applies to the first step
  std::optional<SE3d> known_pose;  // T_world_cam known at this step
  int group_id = -1;
  CameraHealth health;

  // Features of this step associated with static points that passed the pose gate.
  std::vector<std::pair<PointId, int>> static_inliers;  // (point, feature index)
};

struct MapPoint {
  PointId id = kInvalidPointId;
  PointEstimate estimate;
  MapPointStateMachine machine;
  std::deque<TrackObservation> history;  // all cameras, oldest first
  cv::Mat descriptor;                    // 1 x 32 CV_8U, or empty
  std::int64_t birth_frame = 0;
  std::int64_t last_seen_frame = 0;
  bool has_dynamic_position = false;
  Eigen::Vector3d previous_dynamic_position = Eigen::Vector3d::Zero();

  // This step.
  std::vector<int> seen_cameras;
  std::vector<Eigen::Vector2d> seen_uv;
  bool pose_outlier = false;
  bool dynamic_now = false;  // triangulated from >= 2 cameras at this step
  int num_cameras_now = 0;
};

// The static inlier observations of one step, for bundle adjustment.
struct FrameRecord {
  std::int64_t frame = 0;
  bool keyframe = false;  // kept after it leaves the recent window (ba_keyframes)
  std::vector<char> pose_valid;
  std::vector<SE3d> T_world_cam;
  std::vector<std::vector<std::pair<PointId, Eigen::Vector2d>>> observations;  // per camera: xn
};

// A solved window: the report, the problem (poses T_cam_world and points in the window's order)
// and the observations the outlier pass removed (indices into its observations).
struct SolvedBundle {
  BundleReport report;
  BundleProblem problem;
  std::vector<int> outliers;
};

// A bundle adjustment solving on a worker thread (ba_in_background): what the window held when
// it was copied, so that the correction can be applied to the poses and points as they are when
// it arrives.
struct PendingBundle {
  std::int64_t start_frame = 0;  // the step that copied the window
  std::int64_t apply_frame = 0;  // the step whose start applies the correction
  std::vector<std::pair<std::int64_t, int>> pose_keys;  // (record frame, camera) per pose
  std::vector<SE3d> T_world_cam_before;                 // per pose, as copied
  std::vector<PointId> point_ids;
  std::vector<Eigen::Vector3d> p_world_before;  // per point, as copied
  std::future<SolvedBundle> result;
};

struct SystemState {
  CoSlamOptions options;
  std::vector<CameraSlot> cameras;
  std::vector<const CameraModel*> camera_ptrs;

  std::map<PointId, MapPoint> points;
  PointId next_point_id = 1;

  std::int64_t frame = -1;
  Timestamp t_ns = 0;
  bool has_time = false;
  bool initialised = false;
  std::int64_t initial_frame = -1;
  // The initialisation took the known relative pose as it is (init_trust_known_relative_pose);
  // else bundle adjustment may still turn the cameras of the initial step (bundle_stage.cc).
  bool initial_relative_pose_known = false;
  std::int64_t last_merge_frame = -1'000'000;

  // The last ba_window steps and, before them, the last ba_keyframes keyframes, oldest first.
  std::deque<FrameRecord> records;
  CameraGrouper grouper;
  CameraGroupingResult groups;
  TargetEstimator target;

  // Background bundle adjustment: the solve in flight (or finished and not yet applied), and
  // the report of the last one applied, which the next RunBundleAdjustment call returns.
  std::optional<PendingBundle> pending_bundle;
  std::optional<BundleReport> applied_bundle;

  SystemState(const CoSlamOptions& o) : options(o), grouper(o.grouping), target(o.target) {}
  // Waits for a solve in flight (its thread owns only its copy of the window).
  ~SystemState();
  SystemState(const SystemState&) = delete;
  SystemState& operator=(const SystemState&) = delete;

  bool after_merge() const { return frame - last_merge_frame < options.after_merge_frames; }
  int num_cameras() const { return static_cast<int>(cameras.size()); }
  MapPoint* FindPoint(PointId id) {
    auto it = points.find(id);
    return it == points.end() ? nullptr : &it->second;
  }
  PointId AddPoint(const PointEstimate& estimate, MapPointState state);
  // Removes the point and every association to it.
  void ErasePoint(PointId id);
  // Cuts the track associations to points no longer in the map (after erasing many).
  void DropDanglingAssociations();
};

// A triangulated point the map can use: between min_point_distance_m and max_point_distance_m
// of every view's centre and, with min_angle_deg > 0, seen under that angle at the point from
// two of the centres. The triangulation's own angle test is between the observed rays: rays from
// (almost) one centre that diverge pass it and meet at that centre, where such a point then pins
// the camera's translation in every later pose solve.
bool PlausiblePoint(const CoSlamOptions& o, const Eigen::Vector3d& p_world,
                    std::span<const SE3d> T_cam_world, double min_angle_deg);

// Appends to a history and drops observations older than keep_frames before `frame`.
void AppendHistory(std::deque<TrackObservation>* history, const TrackObservation& obs,
                   int keep_frames);

// The features of cameras a and b with descriptors, matched by descriptor (mutual best, ratio
// test): pairs of feature indices (a's, b's).
std::vector<std::pair<int, int>> MatchCamerasByDescriptor(const SystemState& s, int a,
                                                          int b);  // initialiser.cc
// The features of cameras a and b that have descriptors, matched along the epipolar lines of
// the poses T_world_a, T_world_b (a band of 2 init_max_epipolar_px): pairs of feature indices
// (a's, b's). The initialiser's and a lost camera's placement's second matching.
std::vector<std::pair<int, int>> MatchCamerasAlongEpipolarLines(
    const SystemState& s, int a, int b, const SE3d& T_world_a,
    const SE3d& T_world_b);  // initialiser.cc

// Stages, in the order CoSlamSystem runs them.
bool TryInitialise(SystemState* s, std::string* reason);  // initialiser.cc
void EstimatePoses(SystemState* s);                       // pose_stage.cc
void RecordObservations(SystemState* s);                  // pose_stage.cc
void EstimateInterCameraPoses(SystemState* s);            // bundle_stage.cc
void ClassifyPoints(SystemState* s, MapCounts* counts);   // classify_stage.cc
void MapNewPoints(SystemState* s, MapCounts* counts);     // mapping_stage.cc
// Appends the step's record, flags it a keyframe by the motion since the last one and drops
// what the window no longer holds.
void AddFrameRecord(SystemState* s, FrameRecord record);  // bundle_stage.cc
// A point that has just become static (created from a track, or classified): its earlier
// observations go into the records of the steps that saw them, so that bundle adjustment sees
// the parallax the point was triangulated from, not only the views after it.
void RecordPastObservations(SystemState* s, PointId id,
                            const std::deque<TrackObservation>& history);  // bundle_stage.cc
// Synchronous: solves and applies. ba_in_background: applies a finished solve still pending,
// copies the window and starts its solve; returns the report of the solve applied since the
// last call (nullopt: none).
std::optional<BundleReport> RunBundleAdjustment(SystemState* s);  // bundle_stage.cc
// ba_in_background: at the start of a step, applies the pending solve when its step has come
// (waiting for it if needed). Called by EstimatePoses.
void ApplyPendingBundleAdjustment(SystemState* s);  // bundle_stage.cc

}  // namespace mavis::coslam::internal
