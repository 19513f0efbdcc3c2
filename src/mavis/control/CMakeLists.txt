mavis_add_library(control
  SRCS pid.cc cascaded_position_controller.cc waypoint_sequencer.cc missions.cc
       path_pid.cc reference_path.cc path_follower.cc
  DEPS mavis::base mavis::geometry mavis::sensors)
