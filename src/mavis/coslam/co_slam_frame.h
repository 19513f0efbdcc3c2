#pragma once

// What CoSlamSystem takes and gives per time step. Input: per camera the tracked features of
// the frame (track ids persistent per camera while a KLT track lives, pixels, optional 32-byte
// ORB descriptors for matching across cameras), or "no data" when a camera sent nothing. The
// image path (CoSlamSystem::ProcessImages) builds these with ImageFrontEnd. Output: per camera
// state, pose T_world_cam and health; the dynamic points (the moving target) and the target
// estimate; the camera groups; timings.

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/base/timestamp.h"
#include "mavis/coslam/camera_grouping.h"
#include "mavis/coslam/map_merge.h"
#include "mavis/coslam/map_point_state.h"
#include "mavis/coslam/target_estimator.h"
#include "mavis/geometry/se3.h"

namespace mavis::coslam {

using FeatureTrackId = std::uint64_t;  // per camera; 0 is invalid
using PointId = std::uint64_t;         // map points; 0 is invalid
inline constexpr PointId kInvalidPointId = 0;

struct CameraFeatures {
  bool has_data = true;  // false: the camera sent no frame at this step
  std::vector<FeatureTrackId> track_ids;
  std::vector<Eigen::Vector2d> uv_px;
  // Empty, or track_ids.size() x 32 CV_8U (ORB); descriptor_valid then has one flag per row
  // (empty: all valid).
  cv::Mat descriptors;
  std::vector<std::uint8_t> descriptor_valid;

  int size() const { return static_cast<int>(track_ids.size()); }
  bool has_descriptor(int i) const {
    return !descriptors.empty() && (descriptor_valid.empty() || descriptor_valid[i] != 0);
  }
};

enum class CameraState : std::uint8_t { kInitialising, kTracking, kLost };
std::string_view ToString(CameraState state);

struct CameraHealth {
  int num_features = 0;
  int num_mapped = 0;          // features associated with a map point
  int num_static_inliers = 0;  // static points that passed the pose gate
  int num_static_outliers = 0;
  int num_refound = 0;  // static points re-found by projection at this step (in the pose)
  int num_dynamic = 0;  // dynamic points seen now
  double reprojection_rms_px = 0.0;  // over the static inliers
  bool inter_camera_pose = false;    // pose refined jointly over shared dynamic points
  int frames_without_data = 0;
  // A lost camera the map could not register, placed at this step from this camera's view
  // (their essential matrix, scaled by its mapped points); -1: not.
  int placed_from = -1;
};

struct CameraResult {
  CameraState state = CameraState::kInitialising;
  std::string reason;  // why not tracking (or "no data")
  bool has_data = false;
  bool pose_valid = false;
  SE3d T_world_cam;
  // Of the right perturbation of T_cam_world (pose_optimizer.h), m^2 and rad^2.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  int group_id = -1;
  CameraHealth health;
};

struct DynamicPoint {
  PointId id = kInvalidPointId;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  // triangulated at this step
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  int num_cameras = 0;
};

// Milliseconds per stage of one time step (all cameras).
struct CoSlamTimings {
  double front_end_ms = 0.0;  // KLT + descriptors (ProcessImages only)
  double initialise_ms = 0.0;
  double pose_ms = 0.0;       // tracking, registration, inter-camera pose
  double classify_ms = 0.0;   // dynamic check + map-point state machine + dynamic triangulation
  double grouping_ms = 0.0;   // includes the cross-group matching of the map merge
  double map_merge_ms = 0.0;  // correction and fusion on a merge event
  double mapping_ms = 0.0;
  double ba_ms = 0.0;
  double target_ms = 0.0;
  double total_ms = 0.0;
};

struct MapCounts {
  int num_static = 0;
  int num_dynamic = 0;
  int num_uncertain = 0;
  int num_false_removed = 0;  // this step
  int num_created = 0;        // this step
};

struct CoSlamStep {
  Timestamp t_ns = 0;
  std::int64_t frame = 0;
  bool initialised = false;
  std::string reason;  // while not initialised: what it waits for
  std::vector<CameraResult> cameras;
  std::vector<CameraGroup> groups;
  std::vector<GroupEvent> group_events;
  std::vector<MapMergeReport> map_merges;    // one per pair of groups merged at this step
  std::vector<DynamicPoint> dynamic_points;  // certain dynamic points seen by >= 2 cameras
  TargetEstimate target;
  MapCounts map;
  bool ba_ran = false;
  double ba_final_rms_px = 0.0;
  CoSlamTimings timings;
};

struct MapPointSummary {
  PointId id = kInvalidPointId;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  MapPointState state = MapPointState::kUncertain;
  std::int64_t birth_frame = 0;
  std::int64_t last_seen_frame = 0;
  // (camera, track id) of the features associated with the point now.
  std::vector<std::pair<int, FeatureTrackId>> tracks_now;
};

}  // namespace mavis::coslam
