mavis_add_library(geometry
  SRCS so3.cc se3.cc sim3.cc manifolds.cc umeyama.cc point_cloud.cc triangle_mesh.cc
  DEPS mavis::base Eigen3::Eigen Ceres::ceres)
