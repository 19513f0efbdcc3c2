# The ch. 4 monocular SLAM (owner: slam runs): bench_slam. Tracking time per 752x480 frame with
# the per-stage breakdown, and whether mapping keeps up at 20 Hz, on a room flight rendered at
# start.
if(TARGET mavis::slam AND TARGET mavis::sim)
  mavis_add_benchmark(slam
    SRCS ${CMAKE_CURRENT_LIST_DIR}/slam_bench.cc
    DEPS mavis::slam mavis::sim)
  target_compile_definitions(bench_slam PRIVATE MAVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
