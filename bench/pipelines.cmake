# Dataset export speed: MB/s written and simulated seconds per wall second (owner: export).
if(TARGET mavis::pipelines)
  mavis_add_benchmark(pipelines
    SRCS ${CMAKE_CURRENT_LIST_DIR}/pipelines_bench.cc
    DEPS mavis::pipelines)
endif()
