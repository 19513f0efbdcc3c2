mavis_add_library(features
  SRCS image_pyramid.cc
  DEPS mavis::base mavis::cameras opencv_core opencv_imgproc)
