# bench_features: grid detection, KLT pyramids and KLT tracking with and without the
# forward-backward check, at 160x120 to 640x480 on one thread; ORB, SIFT, matching,
# gain-compensated KLT and thumbnails at SLAM/SfM image sizes.
mavis_add_benchmark(features
  SRCS features_bench.cc
  DEPS mavis::features opencv_imgproc opencv_features2d)
target_include_directories(bench_features PRIVATE ${PROJECT_SOURCE_DIR}/tests/features)
