# bench_vo (owner: vo): FlowOdometry::Process frames/s at 160x120, 320x240, 640x480 on one
# thread, and its stages (homography RANSAC, planar translation). The synthetic floor of the
# vo tests renders the frames once, before timing.
mavis_add_benchmark(vo
  SRCS vo_bench.cc
       ${PROJECT_SOURCE_DIR}/tests/vo/synthetic_floor.cc
  DEPS mavis::vo opencv_imgproc)
target_include_directories(bench_vo PRIVATE ${PROJECT_SOURCE_DIR}/tests/vo)
