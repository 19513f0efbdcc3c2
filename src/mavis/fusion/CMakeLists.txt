mavis_add_library(fusion
  SRCS attitude_filter.cc axis_kalman_filter.cc chi_square.cc flow_kalman_filter.cc
  DEPS mavis::base mavis::geometry mavis::sensors)
