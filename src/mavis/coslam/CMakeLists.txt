# coslam: collaborative visual SLAM with several moving cameras (thesis ch.5, after CoSLAM by Zou
# and Tan): dynamic-point detection, covariance-aware reprojection tests and point refinement,
# the map-point state machine, camera grouping by view overlap. An estimator: it sees
# observations, poses and cameras, never a world or a dataset.
mavis_add_library(coslam
  SRCS dynamic_point_check.cc reprojection_check.cc map_point_state.cc camera_grouping.cc
  DEPS mavis::base mavis::geometry mavis::cameras)
