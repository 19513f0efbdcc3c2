# The toy-drone closed loop of thesis ch. 4 on its own monocular SLAM (owner: drone flight):
# a short hover and a 2 x 2 m square in the room, labelled e2e.
if(TARGET mavis::slam AND TARGET mavis::fusion AND TARGET mavis::control AND TARGET mavis::pipelines)
  mavis_add_test(e2e_drone_flight_test
    SRCS drone_flight_e2e_test.cc
    DEPS mavis::pipelines
    LABELS e2e)
  target_compile_definitions(e2e_drone_flight_test PRIVATE MAVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
