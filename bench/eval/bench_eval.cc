// Speed of the evaluation: every metric on a 10,000-frame sequence with 50 targets (generated
// deterministically here), its parts, and the 200 x 200 linear assignment.
// Run: build-*/bench/eval/bench_eval   (Release build)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/assignment.h"
#include "eval/clear.h"
#include "eval/eao.h"
#include "eval/evaluate.h"
#include "eval/hota.h"
#include "eval/identity.h"
#include "eval/sequence.h"

namespace skytrack::eval {
namespace {

constexpr int kFrames = 10000;
constexpr int kTargets = 50;

// 50 targets wandering in a 1920 x 1080 image, each absent now and then; the tracker sees them
// with box noise, misses 5 %, adds ~3 false positives a frame and fragments or swaps ids rarely.
SequenceInput MakeSequence() {
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> step(0.0, 2.0), jitter(0.0, 1.5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct Target {
    double x, y, w, h;
    bool present;
    int tracker_id;
  };
  std::vector<Target> t(kTargets);
  int next_tracker_id = 1;
  for (auto& g : t) {
    g = {u(rng) * 1800, u(rng) * 950, 30 + 30 * u(rng), 60 + 60 * u(rng), u(rng) < 0.9, next_tracker_id++};
  }
  SequenceInput in;
  in.name = "synthetic";
  for (int f = 1; f <= kFrames; ++f) {
    for (int i = 0; i < kTargets; ++i) {
      Target& g = t[i];
      g.x = std::clamp(g.x + step(rng), 0.0, 1880.0);
      g.y = std::clamp(g.y + step(rng), 0.0, 960.0);
      if (u(rng) < 0.002) g.present = !g.present;  // leaves or re-enters the view
      if (!g.present) continue;
      GroundTruthBox gt;
      gt.frame = f;
      gt.id = i + 1;
      gt.box = {g.x, g.y, g.w, g.h};
      in.gt.push_back(gt);
      if (u(rng) < 0.001) g.tracker_id = next_tracker_id++;  // fragmentation
      if (u(rng) < 0.05) continue;                            // miss
      TrackBox tr;
      tr.frame = f;
      tr.id = g.tracker_id;
      tr.box = {g.x + jitter(rng), g.y + jitter(rng), std::max(1.0, g.w + jitter(rng)),
                std::max(1.0, g.h + jitter(rng))};
      in.tracks.push_back(tr);
    }
    // Occasional swap of two targets' tracker ids.
    if (u(rng) < 0.01) {
      const int a = static_cast<int>(u(rng) * kTargets), b = static_cast<int>(u(rng) * kTargets);
      std::swap(t[a].tracker_id, t[b].tracker_id);
    }
    for (int k = 0; k < 3; ++k) {
      TrackBox fp;
      fp.frame = f;
      fp.id = 1000000 + f * 3 + k;
      fp.box = {u(rng) * 1850, u(rng) * 1000, 40, 80};
      in.tracks.push_back(fp);
    }
  }
  return in;
}

const SequenceInput& Sequence() {
  static const SequenceInput in = MakeSequence();
  return in;
}

const SequenceData& Prepared() {
  static const SequenceData d =
      PrepareSequence("synthetic", Sequence().gt, Sequence().tracks, "gt", "tracks");
  return d;
}

void BM_EvaluateAllMetrics(benchmark::State& state) {
  const SequenceInput& in = Sequence();
  for (auto _ : state) {
    SequenceMetrics m = EvaluateSequence(in);
    benchmark::DoNotOptimize(m.hota.hota[0]);
  }
  state.counters["gt_rows"] = static_cast<double>(in.gt.size());
  state.counters["tracker_rows"] = static_cast<double>(in.tracks.size());
}
BENCHMARK(BM_EvaluateAllMetrics)->Unit(benchmark::kMillisecond);

// The parts: preparation (IoU of every pair, the baseline), then each metric on prepared data.
void BM_PrepareSequence(benchmark::State& state) {
  const SequenceInput& in = Sequence();
  for (auto _ : state) {
    SequenceData d = PrepareSequence(in.name, in.gt, in.tracks, "gt", "tracks");
    benchmark::DoNotOptimize(d.num_gt_dets);
  }
}
BENCHMARK(BM_PrepareSequence)->Unit(benchmark::kMillisecond);

void BM_Hota(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(ComputeHota(Prepared()).tp[0]);
}
BENCHMARK(BM_Hota)->Unit(benchmark::kMillisecond);

void BM_Clear(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(ComputeClear(Prepared()).tp);
}
BENCHMARK(BM_Clear)->Unit(benchmark::kMillisecond);

void BM_Identity(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(ComputeIdentity(Prepared()).idtp);
}
BENCHMARK(BM_Identity)->Unit(benchmark::kMillisecond);

void BM_Eao(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(ComputeEao(ComputeEaoCredits(Prepared())).eao_ouid);
}
BENCHMARK(BM_Eao)->Unit(benchmark::kMillisecond);

Matrix RandomMatrix(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Matrix m(n, n);
  for (double& x : m.data) x = u(rng);
  return m;
}

// Baseline for the assignment: greedy (sort all entries, take the cheapest free pair), which is
// what a tracker would use when it does not need the optimum.
void BM_GreedyAssignment200(benchmark::State& state) {
  const Matrix m = RandomMatrix(200, 99);
  for (auto _ : state) {
    std::vector<int> order(m.data.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return m.data[a] < m.data[b]; });
    std::vector<char> row_used(200, 0), col_used(200, 0);
    double total = 0;
    for (int k : order) {
      const int r = k / 200, c = k % 200;
      if (row_used[r] || col_used[c]) continue;
      row_used[r] = col_used[c] = 1;
      total += m.data[k];
    }
    benchmark::DoNotOptimize(total);
  }
}
BENCHMARK(BM_GreedyAssignment200)->Unit(benchmark::kMicrosecond);

void BM_OptimalAssignment200(benchmark::State& state) {
  const Matrix m = RandomMatrix(200, 99);
  for (auto _ : state) benchmark::DoNotOptimize(SolveMinCost(m).total);
}
BENCHMARK(BM_OptimalAssignment200)->Unit(benchmark::kMicrosecond);

// Sparse IoU-like weights (a few overlaps per row), as in the per-frame matching.
void BM_OptimalAssignment200Sparse(benchmark::State& state) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Matrix m(200, 200);
  for (int r = 0; r < 200; ++r)
    for (int k = 0; k < 3; ++k) m(r, static_cast<int>(u(rng) * 200)) = u(rng);
  for (auto _ : state) benchmark::DoNotOptimize(SolveMaxWeight(m).total);
}
BENCHMARK(BM_OptimalAssignment200Sparse)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace skytrack::eval
