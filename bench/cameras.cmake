# bench_cameras: projection (with and without Jacobian), unprojection and undistortion maps.
mavis_add_benchmark(cameras
  SRCS cameras_bench.cc
  DEPS mavis::cameras)
