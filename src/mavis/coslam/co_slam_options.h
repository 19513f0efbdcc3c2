#pragma once

// Options of CoSlamSystem (co_slam_system.h). Defaults follow CoSLAM (Zou & Tan 2013) and the
// thesis fork where the thesis notes (section 3.2) give a value; the rest are working defaults of
// this implementation, marked as such.

#include <cstdint>

#include "mavis/coslam/camera_grouping.h"
#include "mavis/coslam/dynamic_point_check.h"
#include "mavis/coslam/map_point_state.h"
#include "mavis/coslam/target_estimator.h"

namespace mavis::coslam {

struct CoSlamOptions {
  // Initialisation from the cameras' first overlapping views.
  int init_min_matches = 20;          // unconstrained descriptor matches (seeds of E)
  int init_min_points = 30;           // triangulated points the map must start with
  double init_max_epipolar_px = 2.0;  // essential-matrix RANSAC (Sampson distance)
  double init_min_angle_deg = 1.0;    // triangulation angle of an initial point
  std::uint64_t seed = 1;             // every RANSAC draws from this
  // With known start poses of both cameras: false: the relative pose comes from the images
  // (essential matrix) and the known poses give the frame and the scale (scale + Kabsch);
  // true: the known relative pose is used as it is, no essential matrix (features matched along
  // its epipolar lines). true removes the essential matrix's error (0.65-1 deg on the simulated
  // arena pair) but keeps any error of the known poses: on EuRoC's calibrated stereo pair the
  // bundle adjustment then pulls the cameras 7 % apart (docs/coslam.md), so false is the default.
  bool init_trust_known_relative_pose = false;

  // Per-camera tracking.
  // CoSLAM's PIXEL_ERR_VAR is 10 px^2: its Huber loss and gate then let 3-6 px errors (a KLT
  // track that slid along a brick edge) pull the pose. mavis: 2 px^2 (sigma 1.4 px), measured
  // on the rendered arena pair (docs/coslam.md, "Recorded datasets").
  double pose_pixel_variance = 2.0;      // px^2
  double pose_gate = 2.0;                // Mahalanobis gate (x after_merge_gate_factor after merge)
  double after_merge_gate_factor = 3.0;  // 2 -> 6, as CoSLAM
  int after_merge_frames = 60;
  double pnp_max_error_px = 4.0;
  int min_pose_inliers = 12;      // fewer: the camera is lost this frame
  int lost_after_frames = 3;      // consecutive failed frames before kLost
  int max_missing_frames = 0;     // frames without data before kLost (0: the first one)
  bool refine_points = true;      // sequential EKF update of static inliers (seqTriangulate)
  int register_min_inliers = 20;  // registering a new or lost camera by descriptors + PnP
  // A lost camera the map cannot register is placed from a posed camera it overlaps with (the
  // essential matrix of their matches), scaled by at least this many of their matches that are
  // mapped points of that camera (mavis addition; 0: off; pose_stage.cc).
  int place_min_scale_points = 6;
  // Re-finding static map points by projection (mavis addition, CoSLAM re-finds none): after a
  // camera's pose, every static point it does not track now is projected with that pose and
  // matched by descriptor to an untracked feature within this radius; the pose is then solved
  // again with them. Brings back points that KLT lost or another camera mapped. 0: off.
  double refind_radius_px = 10.0;
  int refind_max_distance = 50;  // Hamming bits (of 256)
  double refind_ratio = 0.8;     // best / second best within the radius

  // Inter- and intra-camera mapping.
  int mapping_interval = 3;          // CoSLAM: every 3 frames
  double epipolar_band_px = 8.0;     // inter-camera candidates within this of the line
  int max_descriptor_distance = 64;  // Hamming bits (of 256)
  double descriptor_ratio = 0.8;     // Lowe ratio between the two best in the band
  double triangulation_max_error_px = 3.0;
  double triangulation_min_angle_deg = 1.0;  // inter-camera
  int intra_min_track_frames = 10;           // intra-camera: track age before triangulation
  // Thesis ch.4: MIN_TRI_ANGLE 5 deg; 8 keeps the poorly conditioned points of low-parallax
  // tracks out, which drove most of the drift in the simulated arena.
  double intra_min_angle_deg = 8.0;
  // Every new or re-triangulated point lies this far from the cameras that see it (mavis
  // addition: degenerate triangulations otherwise land at a camera centre, or kilometres away).
  double min_point_distance_m = 0.3;
  double max_point_distance_m = 40.0;
  int max_points_per_camera = 800;  // CoSLAM nMaxMapPts: no new points above this
  int history_frames = 60;          // observation history kept per track and point
  int active_frames = 250;  // CoSLAM numActFrm: unseen static points dropped after; 0: never

  // Classification.
  double classify_pixel_variance = 12.0;  // CoSLAM pixelVar (thesis fork: 3)
  DynamicPointCheckOptions dynamic_check{};
  MapPointStateOptions state{};
  double max_sigma_depth_ratio = 0.2;  // well conditioned: sqrt(trace cov) <= this x distance

  // Camera groups.
  CameraGroupingOptions grouping{};

  // Bundle adjustment every ba_interval frames over the last ba_window frames of every tracking
  // camera and the last ba_keyframes keyframes before them; the oldest ba_fixed_keyframes
  // records of the window are held fixed (the oldest frame when there is no keyframe yet). A
  // keyframe is a step at which a posed camera has moved keyframe_min_baseline_ratio of its
  // points' median depth, or turned keyframe_min_rotation_deg, since the last keyframe (mavis
  // addition: CoSLAM's window is recent frames only; the fixed older views hold the scale the
  // start gave, halving the metric error from exact start poses, docs/coslam.md).
  int ba_interval = 10;  // 0: off
  int ba_window = 20;
  int ba_keyframes = 10;  // 0: recent frames only
  int ba_fixed_keyframes = 2;
  double keyframe_min_baseline_ratio = 0.05;
  double keyframe_min_rotation_deg = 5.0;
  int ba_max_iterations = 15;
  double ba_huber_px = 2.0;
  // Observations left above this by a solve are removed and the window solved again (mavis
  // addition; 0: off).
  double ba_outlier_px = 3.0;
  // true: the step that starts a bundle adjustment copies the window and a worker thread solves
  // it while the next steps run; the correction is applied at the start of the step
  // ba_apply_after_frames later (that step waits for the solve if it has not finished), to the
  // poses and points as they are then (see bundle_stage.cc). The result does not depend on the
  // solver's speed: runs with the same input and seed are identical. false: solved and applied
  // within the step that starts it.
  bool ba_in_background = false;
  int ba_apply_after_frames = 5;  // 1 .. ba_interval

  // Inter-camera pose estimation: a camera with fewer static inliers than this is re-estimated
  // jointly with the other cameras of its group over the dynamic points they share.
  int inter_camera_min_static = 40;  // CoSLAM's intended trigger; 0: off
  int inter_camera_max_dynamic = 60;

  // Target from the certain dynamic points.
  TargetEstimatorOptions target{};

  void Check() const;  // throws InvalidOptions naming the field
};

}  // namespace mavis::coslam
