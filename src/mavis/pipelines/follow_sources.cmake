# The target-following loop of thesis ch. 5 (mavis follow scenarios/arena_orbit.yaml):
# collaborative SLAM over the robots' cameras and one orbit controller per robot. Needs the
# coslam and control modules; MAVIS_PIPELINES_FOLLOW tells the commands that it is there.
if(TARGET mavis::coslam AND TARGET mavis::control)
  list(APPEND _pipeline_srcs follow.cc follow_metrics.cc follow_run_folder.cc follow_scenario.cc)
  cmake_language(DEFER CALL target_compile_definitions mavis_pipelines PUBLIC
                 MAVIS_PIPELINES_FOLLOW)
endif()
