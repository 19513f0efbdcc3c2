# The toy-drone closed loop of thesis ch. 4 (mavis fly scenarios/ardrone_*.yaml): monocular SLAM,
# the drone EKF and the PID path follower in the simulator. Needs the slam, fusion and control
# modules; MAVIS_PIPELINES_DRONE_FLIGHT tells the commands that it is there.
if(TARGET mavis::slam AND TARGET mavis::fusion AND TARGET mavis::control)
  list(APPEND _pipeline_srcs drone_flight.cc drone_flight_scenario.cc drone_flight_metrics.cc
       drone_flight_run_folder.cc)
  cmake_language(DEFER CALL target_compile_definitions mavis_pipelines PUBLIC
                 MAVIS_PIPELINES_DRONE_FLIGHT)
endif()
