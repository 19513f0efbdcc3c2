# EuRoC CSV parsing throughput, depth PNG and sensor-row writing of the sim export (owner: euroc).
mavis_add_benchmark(io_euroc SRCS io_euroc_bench.cc DEPS mavis::io)
