#include "mavis/coslam/co_slam_options.h"

#include "mavis/base/errors.h"

namespace mavis::coslam {

void CoSlamOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(init_min_matches, 8);
  MAVIS_CHECK_OPTION_GE(init_min_points, 5);
  MAVIS_CHECK_OPTION_GE(place_min_scale_points, 0);
  MAVIS_CHECK_OPTION_GT(init_max_epipolar_px, 0.0);
  MAVIS_CHECK_OPTION_GE(init_min_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_GT(pose_pixel_variance, 0.0);
  MAVIS_CHECK_OPTION_GT(pose_gate, 0.0);
  MAVIS_CHECK_OPTION_GE(after_merge_gate_factor, 1.0);
  MAVIS_CHECK_OPTION_GE(after_merge_frames, 0);
  MAVIS_CHECK_OPTION_GT(pnp_max_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(min_pose_inliers, 6);
  MAVIS_CHECK_OPTION_GE(lost_after_frames, 1);
  MAVIS_CHECK_OPTION_GE(max_missing_frames, 0);
  MAVIS_CHECK_OPTION_GE(register_min_inliers, 6);
  MAVIS_CHECK_OPTION_GE(refind_radius_px, 0.0);
  MAVIS_CHECK_OPTION_GE(refind_max_distance, 0);
  MAVIS_CHECK_OPTION_GT(refind_ratio, 0.0);
  MAVIS_CHECK_OPTION_GE(mapping_interval, 1);
  MAVIS_CHECK_OPTION_GT(epipolar_band_px, 0.0);
  MAVIS_CHECK_OPTION_GE(max_descriptor_distance, 0);
  MAVIS_CHECK_OPTION_GT(descriptor_ratio, 0.0);
  MAVIS_CHECK_OPTION_GT(triangulation_max_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(triangulation_min_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_GE(intra_min_track_frames, 2);
  MAVIS_CHECK_OPTION_GE(intra_min_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_GT(min_point_distance_m, 0.0);
  MAVIS_CHECK_OPTION_GT(max_point_distance_m, min_point_distance_m);
  MAVIS_CHECK_OPTION_GT(max_points_per_camera, 0);
  MAVIS_CHECK_OPTION_GE(history_frames, dynamic_check.max_frames);
  MAVIS_CHECK_OPTION_GE(active_frames, 0);
  MAVIS_CHECK_OPTION_GT(classify_pixel_variance, 0.0);
  MAVIS_CHECK_OPTION_GT(max_sigma_depth_ratio, 0.0);
  MAVIS_CHECK_OPTION_GE(ba_interval, 0);
  MAVIS_CHECK_OPTION_GE(ba_window, 2);
  MAVIS_CHECK_OPTION_GE(ba_keyframes, 0);
  MAVIS_CHECK_OPTION_GE(ba_fixed_keyframes, 1);
  MAVIS_CHECK_OPTION_GT(keyframe_min_baseline_ratio, 0.0);
  MAVIS_CHECK_OPTION_GT(keyframe_min_rotation_deg, 0.0);
  MAVIS_CHECK_OPTION_GE(ba_max_iterations, 1);
  MAVIS_CHECK_OPTION_GT(ba_huber_px, 0.0);
  MAVIS_CHECK_OPTION_GE(ba_outlier_px, 0.0);
  MAVIS_CHECK_OPTION_GE(ba_apply_after_frames, 1);
  if (ba_interval > 0) MAVIS_CHECK_OPTION_LE(ba_apply_after_frames, ba_interval);
  MAVIS_CHECK_OPTION_GE(inter_camera_min_static, 0);
  MAVIS_CHECK_OPTION_GE(inter_camera_max_dynamic, 1);
  dynamic_check.Check();
  state.Check();
  grouping.Check();
  target.Check();
}

}  // namespace mavis::coslam
