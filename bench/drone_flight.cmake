# The toy-drone closed loop of thesis ch. 4 (owner: drone flight): bench_drone_flight. One control
# step (navdata updates, EKF estimate, path follower, command) and one frame of the whole loop
# (rendering, SLAM, EKF, control) on a short hover in the room.
if(TARGET mavis::pipelines AND TARGET mavis::slam AND TARGET mavis::fusion AND TARGET mavis::control)
  mavis_add_benchmark(drone_flight
    SRCS ${CMAKE_CURRENT_LIST_DIR}/drone_flight_bench.cc
    DEPS mavis::pipelines)
  target_compile_definitions(bench_drone_flight PRIVATE MAVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
