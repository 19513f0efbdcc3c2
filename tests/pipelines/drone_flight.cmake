# The toy-drone SLAM flight's scenario section and bad input (owner: drone flight); no rendering.
if(TARGET mavis::slam AND TARGET mavis::fusion AND TARGET mavis::control AND TARGET mavis::pipelines)
  mavis_add_test(pipelines_drone_flight_test
    SRCS drone_flight_scenario_test.cc drone_flight_metrics_test.cc
    DEPS mavis::pipelines)
endif()
