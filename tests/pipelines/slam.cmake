# Bad input to `mavis slam` (owner: slam runs). The command file is compiled into the test, and
# with the mavis binary configured its exit code is checked too.
if(TARGET mavis::slam AND TARGET mavis::pipelines)
  mavis_add_test(pipelines_slam_input_test
    SRCS slam_input_test.cc ${PROJECT_SOURCE_DIR}/apps/commands/slam_command.cc
         ${PROJECT_SOURCE_DIR}/apps/commands/eval_report.cc
    DEPS mavis::pipelines CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgcodecs)
  target_include_directories(pipelines_slam_input_test PRIVATE ${PROJECT_SOURCE_DIR}/apps)
  if(TARGET mavis)
    target_compile_definitions(pipelines_slam_input_test PRIVATE MAVIS_CLI="$<TARGET_FILE:mavis>")
    add_dependencies(pipelines_slam_input_test mavis)
  endif()
endif()
