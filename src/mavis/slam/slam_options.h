#pragma once

// SlamOptions: every constant of the monocular SLAM, defaulting to the thesis' values
// (thesis-notes.md section 2.3) scaled where they are pixel sizes of a 640x480-class image.

#include <cstdint>

#include "mavis/features/feature_tracker.h"

namespace mavis::slam {

// The KLT front end of the SLAM: ~300 corners at least 10 px apart (thesis: 512 and 10 px; 300
// keep the per-frame cost within the 8 ms budget at 752x480), a 21x21 window over 4 levels
// (thesis: 31x31 over 3; the smaller window with one more level reaches the same motion at half
// the cost) and a forward-backward check.
inline features::FeatureTrackerOptions DefaultSlamTrackerOptions() {
  features::FeatureTrackerOptions o;
  o.detector.max_features = 300;
  o.detector.min_distance_px = 10.0;
  o.detector.border_px = 8;
  o.detector.min_corner_gradient = 3.0;
  o.klt.window_size_px = 21;
  o.klt.num_levels = 4;
  o.klt.max_iterations = 20;
  o.klt.epsilon_px = 0.03;
  o.klt.max_forward_backward_error_px = 1.0;
  o.klt.border_px = 4.0;
  return o;
}

struct SlamOptions {
  // detector, klt and min_track_distance_px are used; tracker.detect_interval is not (below).
  features::FeatureTrackerOptions tracker = DefaultSlamTrackerOptions();
  int detect_interval = 5;  // re-detect every 5 frames (and whenever mapped tracks run short)

  // Initialisation (two keyframes)
  double init_min_parallax_deg = 2.0;
  // Beyond the thesis, for forward motion (a car, a drone flying ahead), where points near the
  // focus of expansion have no parallax however far the camera goes: a pair whose median
  // parallax is only init_min_median_parallax_deg is accepted when at least
  // init_min_wide_points of its points are triangulated with init_min_parallax_deg or more.
  // A still or rotating camera has neither, so it still waits.
  double init_min_median_parallax_deg = 1.0;
  int init_min_wide_points = 50;
  // Candidate first keyframes: a new one every init_reference_interval frames, at most
  // init_max_references kept (the oldest stays while it shares enough tracks, the newer ones make
  // room); every frame is tried against the oldest first (the longest baseline), then the newer
  // ones.
  int init_reference_interval = 5;
  int init_max_references = 4;
  int init_min_inliers = 80;
  double init_max_error_px = 2.0;
  double init_max_behind_ratio = 0.2;
  double init_min_metric_translation_m = 0.05;  // with the metric hook only
  double init_max_direction_error_deg = 30.0;   // with the metric hook only
  // The first keyframe candidate is replaced by the current frame when fewer than this
  // fraction of its tracks still live (the pair would have too few spanning tracks).
  double init_min_surviving_ratio = 0.5;

  // Tracking
  double max_reprojection_error_px = 10.0;   // MAX_REPROJECT_ERR
  double small_reprojection_error_px = 5.0;  // SMALL_REPROJECT_ERR
  int outlier_frames_to_false = 10;          // frmNumOutlier
  double max_outlier_ratio = 0.6;
  double min_track_ratio = 0.6;  // fewer surviving mapped tracks: failure
  int min_pose_inliers = 12;
  double pose_huber_px = 2.0;

  // Rotation from the images (beyond the thesis; PTAM's small blurry image alignment, see
  // internal/rotation_aligner.h): every frame, the rotation since the previous frame is also
  // measured by aligning align_width_px wide blurred images, started from the
  // constant-velocity prediction and from no motion. When it differs from the prediction by
  // more than align_min_correction_deg (a shaken multirotor swings 20-30 deg in one frame with
  // its rate reversing, which no motion model foresees), it replaces the predicted rotation
  // that starts KLT; smaller corrections keep the prediction, whose translation part is
  // better. When the rotation between the frames exceeds derotate_min_angle_deg, KLT follows
  // the tracks from the previous image warped by that rotation (LK's window cannot turn).
  bool align_rotation = true;
  int align_width_px = 80;
  double align_min_correction_deg = 2.0;
  double derotate_min_angle_deg = 3.0;

  // Keyframes
  int keyframe_min_frames = 10;
  double keyframe_baseline_ratio = 0.5;  // of the running mean baseline (last 20 keyframes)
  double keyframe_old_point_ratio = 0.6;
  double keyframe_new_point_ratio = 0.3;
  int keyframe_active = 5;  // nNearestKeyFrm: the baseline rule looks at the last 5 keyframes
  // Beyond the thesis: a keyframe is also made (after keyframe_min_frames / 2 frames) when
  // fewer mapped tracks than this remain, so that new points arrive before tracking fails.
  int keyframe_min_mapped_tracks = 80;
  // And after keyframe_critical_min_frames frames, whatever the baseline, when fewer than this
  // remain (twice min_pose_inliers: tracking is about to fail, as in a turn).
  int keyframe_critical_mapped_tracks = 40;
  int keyframe_critical_min_frames = 2;

  // Mapping
  double triangulation_min_angle_deg = 1.5;  // thesis MIN_TRI_ANGLE 5; see docs for the tuning
  double triangulation_max_error_px = 4.0;   // thesis 6 px at 320x240-class video
  double triangulation_sigma_px = 1.414;     // DETECT_ERR_VAR = 2 px^2
  int local_ba_free_keyframes = 5;
  int local_ba_fixed_keyframes = 2;
  // Beyond the thesis: keyframes outside the window that share at least local_ba_min_shared_points
  // points with its free keyframes are held fixed in it too (the most shared first), so that
  // the window stays tied to the map it was tracked against (after relocalisation, a loaded map).
  int local_ba_covisible_fixed_keyframes = 8;
  int local_ba_min_shared_points = 10;
  int local_ba_iterations = 30;
  double ba_huber_px = 2.0;
  double redundant_keyframe_ratio = 0.9;  // keyframes whose points 90 % others see are culled
  bool mapping_thread = true;             // false: deterministic single-thread mode

  // Re-finding dropped points (beyond the thesis, whose points are never found again once their
  // track is lost): on the frames that detect new corners while fewer than
  // refind_below_mapped_tracks tracks are mapped, the good points of the newest refind_keyframes
  // keyframes that no track carries are matched by projection (within refind_radius_px, ORB
  // Hamming distance <= refind_max_hamming, reloc_match_ratio) and get a track again. The
  // default runs it on every such frame: at 150, second flights into a saved map kept only 7 of
  // 10 trials within 0.10 m (9 of 10 always on); lower it to save the ORB detection when the
  // map is well covered.
  bool refind_points = true;
  int refind_below_mapped_tracks = 1000;
  int refind_keyframes = 10;
  double refind_radius_px = 10.0;
  int refind_max_hamming = 50;

  // Recovery by projection (beyond the thesis; ORB-SLAM's search of the local map by projection
  // from the motion model): when a frame fails the tracking rules above, the good points of the
  // newest refind_keyframes keyframes are projected with the predicted pose (the measured
  // rotation when aligned) and matched by ORB within rescue_radius_px; a robust pose on the
  // matched corners with rescue_min_inliers inliers keeps the frame TRACKING (tracks restart at
  // the inliers) instead of LOST, and the motion model is kept.
  bool rescue_by_projection = true;
  double rescue_radius_px = 24.0;
  int rescue_min_inliers = 30;

  // Relocalisation
  int thumbnail_width_px = 100;
  double max_thumbnail_cost = 55.0;  // RMS grey-level difference of the zero-mean thumbnails
  // The best keyframes by thumbnail cost are tried, the most descriptor matches first (3 found
  // the wrong part of the map for second flights 15 deg off the first flight's heading).
  int reloc_candidates = 8;
  int reloc_max_features = 1000;  // FAST corners described in the query image
  int reloc_fast_threshold = 20;
  double reloc_match_ratio = 0.8;  // Lowe's ratio on Hamming distances
  int reloc_min_matches = 30;
  double reloc_pnp_error_px = 5.0;
  int reloc_pnp_iterations = 100;
  // A PnP with at least this many (but fewer than reloc_min_matches) inliers is verified by
  // projecting the local map of the candidate (its reloc_local_keyframes most covisible
  // keyframes) with its pose; reloc_min_matches inliers after that accept it (ORB-SLAM: 10
  // and 50). Set it to reloc_min_matches to switch the verification off.
  int reloc_min_pnp_inliers = 12;
  int reloc_local_keyframes = 8;
  // A map that cannot be relocalised into (the camera has flown where the map never was) is
  // given up after this long lost on images with enough corners (blank or black frames do not
  // count): the map is discarded and a new one initialised, and the frames say so. A loaded
  // map (LoadMap) is never given up. 0 = never.
  double reinit_after_lost_s = 3.0;

  std::uint64_t seed = 1;
  void Check() const;  // InvalidOptions naming the option that is out of range
};

}  // namespace mavis::slam
