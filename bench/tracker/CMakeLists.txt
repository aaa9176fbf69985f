# Associator benchmarks: greedy vs MHT against targets, clutter and N-scan depth; the
# re-acquisition matching step (reacquire_bench.cc, BM_ReacquireMatch).
# Build Release; run ./build-<you>/bench/tracker/bench_tracker (--benchmark_filter=... to pick).
skytrack_add_benchmark(bench_tracker SOURCES tracker_bench.cc reacquire_bench.cc
  LIBS skytrack_tracker skytrack_tracker_reacquire)
# Every registered configuration (the learned ones with the shipped models) on simulated crowds
# of 10 / 40 / 100 walkers with 0 / 10 / 30 false alarms a frame (crowd_bench.cc, BM_Crowd).
skytrack_add_benchmark(bench_crowd SOURCES crowd_bench.cc
  LIBS skytrack_tracker_learned skytrack_tracker skytrack_sim skytrack_eval skytrack_scenario skytrack_core)
