#include "mavis/slam/slam_options.h"
#include "mavis/base/errors.h"

namespace mavis::slam {

void SlamOptions::Check() const {
  tracker.Check();
  MAVIS_CHECK_OPTION_GE(detect_interval, 1);
  MAVIS_CHECK_OPTION_GT(init_min_parallax_deg, 0.0);
  MAVIS_CHECK_OPTION_GT(init_min_median_parallax_deg, 0.0);
  MAVIS_CHECK_OPTION_LE(init_min_median_parallax_deg, init_min_parallax_deg);
  MAVIS_CHECK_OPTION_GE(init_min_wide_points, 8);
  MAVIS_CHECK_OPTION_GE(init_reference_interval, 1);
  MAVIS_CHECK_OPTION_GE(init_max_references, 1);
  MAVIS_CHECK_OPTION_GE(init_min_inliers, 8);
  MAVIS_CHECK_OPTION_GT(init_max_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(init_max_behind_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(init_max_behind_ratio, 1.0);
  MAVIS_CHECK_OPTION_GE(init_min_metric_translation_m, 0.0);
  MAVIS_CHECK_OPTION_GT(init_max_direction_error_deg, 0.0);
  MAVIS_CHECK_OPTION_GE(init_min_surviving_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(init_min_surviving_ratio, 1.0);
  MAVIS_CHECK_OPTION_GT(max_reprojection_error_px, 0.0);
  MAVIS_CHECK_OPTION_GT(small_reprojection_error_px, 0.0);
  MAVIS_CHECK_OPTION_LE(small_reprojection_error_px, max_reprojection_error_px);
  MAVIS_CHECK_OPTION_GE(outlier_frames_to_false, 0);
  MAVIS_CHECK_OPTION_GE(max_outlier_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(max_outlier_ratio, 1.0);
  MAVIS_CHECK_OPTION_GE(min_track_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(min_track_ratio, 1.0);
  MAVIS_CHECK_OPTION_GE(min_pose_inliers, 6);
  MAVIS_CHECK_OPTION_GT(pose_huber_px, 0.0);
  MAVIS_CHECK_OPTION_GE(align_width_px, 16);
  MAVIS_CHECK_OPTION_GE(align_min_correction_deg, 0.0);
  MAVIS_CHECK_OPTION_GE(derotate_min_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_GE(keyframe_min_frames, 1);
  MAVIS_CHECK_OPTION_GE(keyframe_baseline_ratio, 0.0);
  MAVIS_CHECK_OPTION_GE(keyframe_old_point_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(keyframe_old_point_ratio, 1.0);
  MAVIS_CHECK_OPTION_GE(keyframe_new_point_ratio, 0.0);
  MAVIS_CHECK_OPTION_GE(keyframe_active, 1);
  MAVIS_CHECK_OPTION_GE(keyframe_min_mapped_tracks, 0);
  MAVIS_CHECK_OPTION_GT(triangulation_min_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_GT(triangulation_max_error_px, 0.0);
  MAVIS_CHECK_OPTION_GT(triangulation_sigma_px, 0.0);
  MAVIS_CHECK_OPTION_GE(keyframe_critical_mapped_tracks, 0);
  MAVIS_CHECK_OPTION_GE(keyframe_critical_min_frames, 1);
  MAVIS_CHECK_OPTION_GE(refind_below_mapped_tracks, 0);
  MAVIS_CHECK_OPTION_GE(refind_keyframes, 1);
  MAVIS_CHECK_OPTION_GT(refind_radius_px, 0.0);
  MAVIS_CHECK_OPTION_GE(refind_max_hamming, 0);
  MAVIS_CHECK_OPTION_GE(local_ba_free_keyframes, 1);
  MAVIS_CHECK_OPTION_GE(local_ba_fixed_keyframes, 1);
  MAVIS_CHECK_OPTION_GE(local_ba_covisible_fixed_keyframes, 0);
  MAVIS_CHECK_OPTION_GE(local_ba_min_shared_points, 1);
  MAVIS_CHECK_OPTION_GE(local_ba_iterations, 1);
  MAVIS_CHECK_OPTION_GT(ba_huber_px, 0.0);
  MAVIS_CHECK_OPTION_GT(redundant_keyframe_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(redundant_keyframe_ratio, 1.0);
  MAVIS_CHECK_OPTION_GT(rescue_radius_px, 0.0);
  MAVIS_CHECK_OPTION_GE(rescue_min_inliers, min_pose_inliers);
  MAVIS_CHECK_OPTION_GE(thumbnail_width_px, 8);
  MAVIS_CHECK_OPTION_GT(max_thumbnail_cost, 0.0);
  MAVIS_CHECK_OPTION_GE(reloc_candidates, 1);
  MAVIS_CHECK_OPTION_GE(reloc_max_features, 50);
  MAVIS_CHECK_OPTION_GE(reloc_fast_threshold, 1);
  MAVIS_CHECK_OPTION_GT(reloc_match_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(reloc_match_ratio, 1.0);
  MAVIS_CHECK_OPTION_GE(reloc_min_matches, 4);
  MAVIS_CHECK_OPTION_GT(reloc_pnp_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(reloc_pnp_iterations, 1);
  MAVIS_CHECK_OPTION_GE(reloc_min_pnp_inliers, 4);
  MAVIS_CHECK_OPTION_LE(reloc_min_pnp_inliers, reloc_min_matches);
  MAVIS_CHECK_OPTION_GE(reloc_local_keyframes, 0);
  MAVIS_CHECK_OPTION_GE(reinit_after_lost_s, 0.0);
}

}  // namespace mavis::slam
