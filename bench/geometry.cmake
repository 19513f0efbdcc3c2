# Lie-group micro-benchmarks: bench_geometry (owner: geometry).
mavis_add_benchmark(geometry
  SRCS geometry_bench.cc
  DEPS mavis::geometry)
