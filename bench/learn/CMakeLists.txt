skytrack_add_benchmark(bench_learn
  SOURCES bench_learn.cc
  LIBS skytrack_learn skytrack_learn_data skytrack_tracker_learned)
