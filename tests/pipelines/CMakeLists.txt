# Tests of the pipelines (owner of the sim export: export). Added when the library is built.
if(TARGET mavis::pipelines)
  add_library(mavis_pipelines_test_util STATIC sim_export_test_util.cc)
  target_include_directories(mavis_pipelines_test_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(mavis_pipelines_test_util PUBLIC mavis::sim fmt::fmt)

  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim_export_test.cc)
    mavis_add_test(pipelines_sim_export_test
      SRCS sim_export_test.cc progress_bar_test.cc
      DEPS mavis::pipelines mavis_pipelines_test_util opencv_imgcodecs)
  endif()

  # The command file is compiled into its test, so it is tested whether or not the mavis target
  # is configured.
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim_command_test.cc)
    mavis_add_test(pipelines_sim_command_test
      SRCS sim_command_test.cc ${PROJECT_SOURCE_DIR}/apps/commands/sim_command.cc
      DEPS mavis::pipelines mavis_pipelines_test_util CLI11::CLI11)
    target_include_directories(pipelines_sim_command_test PRIVATE ${PROJECT_SOURCE_DIR}/apps)
  endif()
endif()

# Later capabilities list their own cases, one owner a file.
foreach(_part slam recon mvs drone_flight active_model follow plan_flight coslam_dataset)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${_part}.cmake OPTIONAL)
endforeach()
