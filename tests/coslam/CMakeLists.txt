mavis_add_test(coslam_test
  SRCS dynamic_point_check_test.cc reprojection_check_test.cc map_point_state_test.cc
       camera_grouping_test.cc
  DEPS mavis::coslam mavis::cameras mavis::geometry)
