# Vehicle and sensor-model benchmarks (owner: vehicles): bench_sim_vehicles.
if(TARGET mavis::sim)
  mavis_add_benchmark(sim_vehicles
    SRCS ${CMAKE_CURRENT_LIST_DIR}/sim_vehicles_bench.cc
    DEPS mavis::sim)
endif()
