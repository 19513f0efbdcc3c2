#pragma once

// CoSlamSystem: collaborative visual SLAM with 2-4 synchronised calibrated cameras moving
// independently (thesis ch.5, after CoSLAM by Zou & Tan, TPAMI 2013). One call per time step
// with one image (or feature set) per camera; it returns each camera's state and pose, the
// certain dynamic points and the target estimate. Per step:
//  1. per camera: KLT tracks carry map-point associations; a tracking camera's pose comes from
//     the static points it sees (pose-only optimisation from a constant-velocity prediction,
//     PnP-RANSAC as fallback) with the Mahalanobis gate of point and pose covariance; gated
//     inliers refine their points by a sequential EKF update, outliers become uncertain. A new
//     or lost camera registers by ORB matching against the map + PnP-RANSAC; a camera without
//     data for more than max_missing_frames steps is kLost ("no data for N steps");
//  2. classification: the epipolar test over each track's recent frames, static and
//     current-frame multi-view triangulations with their Mahalanobis tests, and the map-point
//     state machine (static / dynamic / uncertain / false); dynamic points are re-triangulated
//     from the cameras that see them now. A point becomes (or stays) dynamic only when some
//     camera's own track fails to fit a static point and none fits one: that rejects the
//     "ghosts" of wrong inter-camera matches, which are consistent at every instant;
//  3. camera groups by shared points and view overlap, with split and merge events;
//  4. a camera with too few static inliers is re-estimated jointly with the other cameras of
//     its group over the dynamic points they see at the same time (inter-camera pose, Ceres);
//  5. mapping (every mapping_interval steps): inter-camera points from features matched along
//     epipolar lines between cameras of one group, intra-camera points from long tracks;
//  6. bundle adjustment (Ceres), synchronous every ba_interval steps over the last ba_window
//     steps of all cameras and the static points they see (the oldest step held fixed);
//  7. the target from the certain dynamic points (TargetEstimator).
//
// Groups that map apart drift apart and map the same structure twice; ORB matching between the
// current views of cameras in different groups (map_merge.h) adds the evidence the grouping
// needs to see them meet, and a merge event merges the maps: one similarity moves the smaller
// group's poses and points onto the reference group, and the duplicate points are fused. A
// group merge also raises the pose gate and the epipolar threshold for after_merge_frames steps.
//
// Initialisation: the first step at which two cameras' views overlap enough: ORB matches,
// essential matrix, more matches along its epipolar lines, the essential matrix again, relative
// pose, triangulation; all initial points start static (nothing tells them apart yet). The map
// frame is then camera a's frame with unit baseline, or - when both cameras have known poses at
// that step (SetKnownStartPoses, or known_T_world_cam) - the metric world frame by scale +
// Kabsch (metric_alignment.h), or with init_trust_known_relative_pose the known relative pose
// as it is (matched along its epipolar lines, no essential matrix). T_world_cam maps camera
// coordinates to that frame. Time: int64 ns, strictly increasing.
//
// Bad input (wrong camera count, image size or type, time not increasing, inconsistent feature
// sets) throws InputError; a camera that cannot be tracked is a state (kLost with a reason).
// Deterministic: no threads, seeded RANSAC.

#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "mavis/base/timestamp.h"
#include "mavis/cameras/camera_model.h"
#include "mavis/coslam/co_slam_frame.h"
#include "mavis/coslam/co_slam_options.h"
#include "mavis/coslam/image_front_end.h"
#include "mavis/coslam/map_merge.h"
#include "mavis/geometry/se3.h"

namespace mavis::coslam {

namespace internal {
struct SystemState;
class MapMerger;
}  // namespace internal

class CoSlamSystem {
 public:
  CoSlamSystem(std::vector<std::shared_ptr<const CameraModel>> cameras,
               const CoSlamOptions& options = {},
               const ImageFrontEndOptions& front_end_options = {},
               const MapMergeOptions& merge_options = {});
  ~CoSlamSystem();
  CoSlamSystem(const CoSlamSystem&) = delete;
  CoSlamSystem& operator=(const CoSlamSystem&) = delete;

  // Known T_world_cam of every camera at the first step (nullopt: unknown), the same as passing
  // them as known_T_world_cam to the first Process call. Must be called before the first step.
  void SetKnownStartPoses(std::span<const std::optional<SE3d>> T_world_cam);

  // One image per camera, CV_8UC1 of the camera's size; an empty Mat means "no frame from this
  // camera at this step". known_T_world_cam: empty, or one optional pose per camera known at
  // this step (start poses, fiducials); the initialisation puts the map into their metric frame
  // when the two cameras it initialises from have one. A pipeline that only knows the start
  // poses and whose first step does not initialise gets a map up to scale.
  CoSlamStep ProcessImages(Timestamp t_ns, std::span<const cv::Mat> images,
                           std::span<const std::optional<SE3d>> known_T_world_cam = {});

  // The same from features tracked elsewhere (or synthesised).
  CoSlamStep ProcessFeatures(Timestamp t_ns, std::span<const CameraFeatures> features,
                             std::span<const std::optional<SE3d>> known_T_world_cam = {});

  int num_cameras() const;
  std::vector<MapPointSummary> MapPoints() const;
  const CoSlamOptions& options() const;

 private:
  std::unique_ptr<internal::SystemState> state_;
  std::unique_ptr<internal::MapMerger> merger_;
  ImageFrontEnd front_end_;
};

}  // namespace mavis::coslam
