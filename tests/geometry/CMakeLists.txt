mavis_add_test(geometry_test
  SRCS so3_test.cc se3_test.cc sim3_test.cc manifolds_test.cc
  DEPS mavis::geometry Ceres::ceres)
