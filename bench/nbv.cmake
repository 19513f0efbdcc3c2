# Coverage evaluation and next-best-view planning (owner: nbv): bench_nbv. Planning time per
# iteration on a model the size of a depth-9 Poisson surface of the structure scene.
if(TARGET mavis::nbv)
  mavis_add_benchmark(nbv
    SRCS ${CMAKE_CURRENT_LIST_DIR}/nbv_bench.cc
    DEPS mavis::nbv)
endif()
