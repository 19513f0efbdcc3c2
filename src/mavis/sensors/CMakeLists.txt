mavis_add_library(sensors
  SRCS calibration.cc
  DEPS mavis::base mavis::geometry mavis::cameras opencv_core)
