# The simulated Bebop 2 flying a capture plan (owner: plan flight): bench_plan_flight, simulated
# seconds per wall second of a 100 m flight.
if(TARGET mavis::pipelines AND TARGET mavis::fusion AND TARGET mavis::control)
  mavis_add_benchmark(plan_flight
    SRCS ${CMAKE_CURRENT_LIST_DIR}/plan_flight_bench.cc
    DEPS mavis::pipelines)
endif()
