# The monocular SLAM runs on datasets (mavis slam): built with the slam module only.
# MAVIS_PIPELINES_SLAM tells the users of the library (apps/commands/slam_command.cc) that they
# are there; the definition waits until the library target exists.
if(TARGET mavis::slam)
  list(APPEND _pipeline_srcs slam_dataset.cc slam_run.cc slam_run_folder.cc)
  cmake_language(DEFER CALL target_compile_definitions mavis_pipelines PUBLIC MAVIS_PIPELINES_SLAM)
endif()
