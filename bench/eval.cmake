# ATE/RPE on long trajectories: bench_eval (owner: eval).
mavis_add_benchmark(eval
  SRCS eval_bench.cc
  DEPS mavis::eval)
