# EuRoC CSV parsing throughput (owner: euroc).
mavis_add_benchmark(io_euroc SRCS io_euroc_bench.cc DEPS mavis::io)
