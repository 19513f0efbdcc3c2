# Controller throughput (owner: fusion-control): bench_control.
if(TARGET mavis::control)
  mavis_add_benchmark(control
    SRCS ${CMAKE_CURRENT_LIST_DIR}/control_bench.cc
    DEPS mavis::control)
endif()
