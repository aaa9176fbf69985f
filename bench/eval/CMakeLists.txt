# bench_eval: all metrics on a synthetic 10,000-frame, 50-target sequence; 200x200 assignment.
skytrack_add_benchmark(bench_eval SOURCES bench_eval.cc LIBS skytrack_eval skytrack_core)
