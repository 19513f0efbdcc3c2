set(_control_srcs pid.cc cascaded_position_controller.cc waypoint_sequencer.cc missions.cc
                  path_pid.cc reference_path.cc path_follower.cc)
# The target-orbit controller of thesis ch.5 (owned with the coslam work).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/orbit_controller.cc)
  list(APPEND _control_srcs orbit_controller.cc)
endif()
mavis_add_library(control
  SRCS ${_control_srcs}
  DEPS mavis::base mavis::geometry mavis::sensors)
