# Kalman filter throughput (owner: fusion-control): bench_fusion.
if(TARGET mavis::fusion)
  mavis_add_benchmark(fusion
    SRCS ${CMAKE_CURRENT_LIST_DIR}/fusion_bench.cc
    DEPS mavis::fusion)
endif()
