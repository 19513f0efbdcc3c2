mavis_add_test(control_test
  SRCS pid_test.cc cascaded_position_controller_test.cc waypoint_sequencer_test.cc
  DEPS mavis::control)
target_include_directories(control_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# Writes the data of docs/figures/fusion_control.png (plotted by plot_fusion_control.py).
if(TARGET mavis::fusion)
  add_executable(fusion_control_figure_data fusion_control_figure_data.cc)
  target_link_libraries(fusion_control_figure_data PRIVATE mavis::fusion mavis::control)
  target_include_directories(fusion_control_figure_data PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
