mavis_add_library(eval
  SRCS association.cc trajectory_alignment.cc trajectory_match.cc error_statistics.cc ate.cc
       rpe.cc synthetic_trajectory.cc
  DEPS mavis::base mavis::geometry)
# TODO(lead): move to mavis_geometry (add umeyama.cc to src/mavis/geometry/CMakeLists.txt SRCS,
# then delete this line).
target_sources(mavis_eval PRIVATE ${PROJECT_SOURCE_DIR}/src/mavis/geometry/umeyama.cc)
