# bench_features (owner: vo): grid detection, KLT pyramids and KLT tracking with and without the
# forward-backward check, at 160x120 and 320x240 on one thread.
mavis_add_benchmark(features
  SRCS features_bench.cc
  DEPS mavis::features opencv_imgproc)
target_include_directories(bench_features PRIVATE ${PROJECT_SOURCE_DIR}/tests/features)
