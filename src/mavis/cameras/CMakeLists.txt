mavis_add_library(cameras
  SRCS camera_model.cc
  DEPS mavis::base mavis::geometry)
