# coslam: collaborative visual SLAM with several moving cameras (thesis ch.5, after CoSLAM by Zou
# and Tan): dynamic-point detection, covariance-aware reprojection tests and point refinement,
# the map-point state machine, camera grouping by view overlap, and the estimator that runs
# them per time step (CoSlamSystem) with the target estimate and the metric alignment. An
# estimator: it sees observations, images, poses and cameras, never a world or a dataset.
set(_coslam_merge_srcs)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/internal/map_merge.cc)
  list(APPEND _coslam_merge_srcs internal/map_merge.cc)
endif()
mavis_add_library(coslam
  SRCS ${_coslam_merge_srcs} dynamic_point_check.cc reprojection_check.cc map_point_state.cc camera_grouping.cc
       target_estimator.cc metric_alignment.cc camera_pose_estimator.cc epipolar_matcher.cc
       image_front_end.cc co_slam_options.cc co_slam_system.cc internal/system_state.cc
       internal/initialiser.cc internal/pose_stage.cc internal/classify_stage.cc
       internal/mapping_stage.cc internal/bundle_stage.cc marker_frame.cc
  DEPS mavis::base mavis::geometry mavis::cameras mavis::features opencv_core opencv_imgproc)
