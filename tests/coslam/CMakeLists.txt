mavis_add_test(coslam_test
  SRCS dynamic_point_check_test.cc reprojection_check_test.cc map_point_state_test.cc
       camera_grouping_test.cc
  DEPS mavis::coslam mavis::cameras mavis::geometry)

mavis_add_test(coslam_system_test
  SRCS co_slam_system_test.cc target_estimator_test.cc metric_alignment_test.cc
       plausible_point_test.cc map_merge_test.cc marker_frame_test.cc past_observations_test.cc
  DEPS mavis::coslam mavis::cameras mavis::geometry)

# Tests of the background bundle adjustment and the per-step speed work (their own owner).
include(${CMAKE_CURRENT_LIST_DIR}/speed.cmake OPTIONAL)
