# TUM trajectory and PLY throughput (owner: formats).
mavis_add_benchmark(io_formats SRCS io_formats_bench.cc DEPS mavis::io)
