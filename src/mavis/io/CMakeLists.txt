mavis_add_library(io
  SRCS field_reader.cc
  DEPS mavis::base mavis::geometry mavis::cameras mavis::sensors yaml-cpp opencv_imgcodecs)
