# Closed-loop World throughput (owner: world): bench_sim_world.
if(TARGET mavis::sim)
  mavis_add_benchmark(sim_world
    SRCS ${CMAKE_CURRENT_LIST_DIR}/sim_world_bench.cc
    DEPS mavis::sim)
endif()
