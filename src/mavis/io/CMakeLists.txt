# The io sources are listed in two files, one per group of formats, so that each list has one
# owner: euroc_sources.cmake (EuRoC/ASL, dataset checks, sensor player) and
# format_sources.cmake (TUM, KITTI, Kalibr YAML, PLY, COLMAP, trajectory files).
set(MAVIS_IO_EUROC_SRCS)
set(MAVIS_IO_FORMAT_SRCS)
include(${CMAKE_CURRENT_SOURCE_DIR}/euroc_sources.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/format_sources.cmake OPTIONAL)

mavis_add_library(io
  SRCS field_reader.cc ${MAVIS_IO_EUROC_SRCS} ${MAVIS_IO_FORMAT_SRCS}
  DEPS mavis::base mavis::geometry mavis::cameras mavis::sensors yaml-cpp
       opencv_core opencv_imgcodecs)
