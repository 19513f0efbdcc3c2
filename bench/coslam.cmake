# Collaborative SLAM (owner: coslam): bench_coslam. The CoSlamSystem step for 2 cameras at
# 640x480 with the per-stage breakdown, on the first seconds of scenarios/arena_orbit.yaml
# rendered once at start (the robots driven by their orbit controllers on the truth).
if(TARGET mavis::coslam AND TARGET mavis::pipelines)
  mavis_add_benchmark(coslam
    SRCS ${CMAKE_CURRENT_LIST_DIR}/coslam_bench.cc
    DEPS mavis::coslam mavis::pipelines mavis::sim mavis::control)
  target_compile_definitions(bench_coslam PRIVATE MAVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
