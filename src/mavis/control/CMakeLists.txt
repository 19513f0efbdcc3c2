mavis_add_library(control
  SRCS pid.cc cascaded_position_controller.cc waypoint_sequencer.cc missions.cc
  DEPS mavis::base mavis::geometry mavis::sensors)
