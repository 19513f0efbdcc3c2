# Two-view and absolute-pose solvers: bench_geometry_two_view (owner: geometry two-view).
mavis_add_benchmark(geometry_two_view
  SRCS geometry_two_view_bench.cc
  DEPS mavis::geometry)
target_include_directories(bench_geometry_two_view PRIVATE ${PROJECT_SOURCE_DIR}/tests/geometry)
