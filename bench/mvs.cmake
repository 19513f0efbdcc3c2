# Linear mesh MVS on the structure_mvs export (owner: recon dense): bench_mvs. Export first:
#   mavis sim scenarios/structure_mvs.yaml --out DIR;  MAVIS_MVS_SCENE=DIR bench_mvs
if(TARGET mavis::recon AND TARGET mavis::eval AND TARGET mavis::io)
  mavis_add_benchmark(mvs
    SRCS ${CMAKE_CURRENT_LIST_DIR}/mvs_bench.cc
    DEPS mavis::recon mavis::eval mavis::io opencv_imgcodecs)
  target_include_directories(bench_mvs PRIVATE ${PROJECT_SOURCE_DIR}/tests/e2e)
endif()
