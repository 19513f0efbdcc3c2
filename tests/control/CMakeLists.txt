mavis_add_test(control_test
  SRCS pid_test.cc cascaded_position_controller_test.cc waypoint_sequencer_test.cc
       path_pid_test.cc reference_path_test.cc path_follower_test.cc
  DEPS mavis::control)
target_include_directories(control_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/orbit_controller_test.cc)
  mavis_add_test(control_orbit_test SRCS orbit_controller_test.cc DEPS mavis::control)
endif()

# The path follower on the simulated AR.Drone 2 (ground-truth state).
if(TARGET mavis::sim)
  mavis_add_test(control_sim_test
    SRCS path_follower_sim_test.cc
    DEPS mavis::control mavis::sim)
endif()

# Writes the data of docs/figures/fusion_control.png (plotted by plot_fusion_control.py).
if(TARGET mavis::fusion)
  add_executable(fusion_control_figure_data fusion_control_figure_data.cc)
  target_link_libraries(fusion_control_figure_data PRIVATE mavis::fusion mavis::control)
  target_include_directories(fusion_control_figure_data PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
