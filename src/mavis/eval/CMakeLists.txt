mavis_add_library(eval
  SRCS association.cc trajectory_alignment.cc trajectory_match.cc error_statistics.cc ate.cc
       rpe.cc synthetic_trajectory.cc model_accuracy.cc observable_surface.cc
  DEPS mavis::base mavis::geometry)
