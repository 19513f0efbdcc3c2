# The optimisers of geometry: pose-only, triangulation, bundle adjustment (owner: geometry).
mavis_add_benchmark(geometry_optimization
  SRCS geometry_optimization_bench.cc
  DEPS mavis::geometry)
