# bench_recon (owner: recon): descriptor matching, incremental SfM on the synthetic scene of the
# recon tests, and the whole sparse pipeline on Middlebury templeSparseRing when it is present.
if(TARGET mavis::recon AND TARGET mavis::pipelines)
  mavis_add_benchmark(recon
    SRCS recon_bench.cc
         ${PROJECT_SOURCE_DIR}/tests/recon/synthetic_scene.cc
    DEPS mavis::recon mavis::pipelines)
  target_include_directories(bench_recon PRIVATE ${PROJECT_SOURCE_DIR}/tests/recon)
  target_compile_definitions(bench_recon PRIVATE MAVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
