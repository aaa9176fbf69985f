# Associator benchmarks: greedy vs MHT against targets, clutter and N-scan depth; the
# re-acquisition matching step (reacquire_bench.cc, BM_ReacquireMatch).
# Build Release; run ./build-<you>/bench/tracker/bench_tracker (--benchmark_filter=... to pick).
skytrack_add_benchmark(bench_tracker SOURCES tracker_bench.cc reacquire_bench.cc
  LIBS skytrack_tracker skytrack_tracker_reacquire)
