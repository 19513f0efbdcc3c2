mavis_add_library(cameras
  SRCS camera_model.cc
       camera_factory.cc
       internal/pinhole_math.cc
       pinhole_camera.cc
       pinhole_equi_camera.cc
       pinhole_fit.cc
       pinhole_radtan_camera.cc
       stereo_rectification.cc
       undistortion.cc
  DEPS mavis::base mavis::geometry opencv_core)
