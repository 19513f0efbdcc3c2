# The ch. 3 closed loop (owner: flight): bench_flight. Per-frame cost of the onboard estimator
# (AHRS + optical-flow VO + KF) at 160x120 and 320x240, and closed-loop simulated seconds per
# wall second (rendering included).
if(TARGET mavis::pipelines AND TARGET mavis::vo AND TARGET mavis::fusion AND TARGET mavis::control)
  mavis_add_benchmark(flight
    SRCS ${CMAKE_CURRENT_LIST_DIR}/flight_bench.cc
    DEPS mavis::pipelines)
  # Finds scenarios/ when run from a build tree.
  target_compile_definitions(bench_flight PRIVATE MAVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
