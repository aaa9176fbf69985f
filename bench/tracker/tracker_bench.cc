// Time per frame of the greedy and MHT associators on deterministic synthetic scenes, against the
// number of targets, the clutter per frame and the N-scan depth (bench/README.md,
// bench/tracker/README.md).
//
// Scene: 1920x1080 image, 30 frames/s; targets with random start, constant velocity (up to
// 4 px/frame) plus 1 px position noise, bouncing off the borders; each target detected with
// P_D = 0.9; clutter boxes uniform over the image. Chips: every target has its own random
// appearance (100x100x3, normalised), seen through one of 3 noisy variants per frame; clutter
// chips come from a pool of random chips. Each benchmark iteration runs a fresh associator over
// the whole sequence (kFrames) and Finish(); counters:
//   fps            frames per second (the headline number)
//   hyp_mean       MHT leaves (track hypotheses) per frame, mean
//   fallbacks      MHT clusters solved approximately (the per-frame budget tripped), per run
//   ids_per_target distinct output ids per ground-truth target (1 = no identity switch)
//   purity         share of output rows whose id is its target's majority id
#include <map>
#include <memory>
#include <random>
#include <set>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "tracker/fuser.h"
#include "tracker/greedy.h"
#include "tracker/mht/mht.h"
#include "tracker/pixel_ekf.h"
#include "tracker/ssd.h"

namespace skytrack::tracker {
namespace {

constexpr int kWidth = 1920, kHeight = 1080, kFrames = 100;
constexpr double kFps = 30.0, kPd = 0.9;

cv::Mat NormalisedChip(const cv::Mat& raw) {
  std::vector<cv::Mat> ch;
  cv::split(raw, ch);
  for (cv::Mat& c : ch) {
    cv::Scalar mean, stddev;
    cv::meanStdDev(c, mean, stddev);
    c = (c - mean[0]) / std::max(stddev[0], 1e-6);
  }
  cv::Mat out;
  cv::merge(ch, out);
  return out;
}

cv::Mat RandomChip(std::mt19937_64& rng) {
  cv::Mat raw(kChipSizePx, kChipSizePx, CV_32FC3);
  std::normal_distribution<float> n(0.f, 1.f);
  // Smooth-ish appearance: 10x10 random blocks, upsampled.
  cv::Mat small(10, 10, CV_32FC3);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x) small.at<cv::Vec3f>(y, x) = {n(rng), n(rng), n(rng)};
  for (int y = 0; y < kChipSizePx; ++y)
    for (int x = 0; x < kChipSizePx; ++x) raw.at<cv::Vec3f>(y, x) = small.at<cv::Vec3f>(y / 10, x / 10);
  return NormalisedChip(raw);
}

cv::Mat NoisyVariant(const cv::Mat& chip, std::mt19937_64& rng, float sigma) {
  cv::Mat noise(chip.size(), chip.type());
  cv::randn(noise, 0, sigma);  // OpenCV's own generator, seeded below
  (void)rng;
  return NormalisedChip(chip + noise);
}

struct Scene {
  std::vector<FrameInput> frames;
  std::vector<std::vector<int>> truth;  // per frame, per observation: target index or -1
  int targets = 0;
};

Scene MakeScene(int targets, int clutter, bool chips) {
  // Trajectories and detections from rng, chips from chip_rng: the scenes with and without
  // chips have the same boxes, so EKF-only and EKF+SSD runs compare on identical detections.
  std::mt19937_64 rng(1000 + 7 * targets + clutter), chip_rng(99 + targets);
  cv::theRNG().state = 12345;
  std::uniform_real_distribution<double> ux(100, kWidth - 100), uy(100, kHeight - 100);
  std::uniform_real_distribution<double> uv(-4, 4), uw(20, 60), u01(0, 1);
  std::normal_distribution<double> noise(0, 1.0);
  struct Target { double cx, cy, vx, vy, w, h; std::vector<cv::Mat> looks; };
  std::vector<Target> ts(targets);
  for (Target& t : ts) {
    t = {ux(rng), uy(rng), uv(rng), uv(rng), uw(rng), 0, {}};
    t.h = 1.5 * t.w;
    if (chips) {
      const cv::Mat base = RandomChip(chip_rng);
      for (int k = 0; k < 3; ++k) t.looks.push_back(NoisyVariant(base, chip_rng, 0.3f));
    }
  }
  std::vector<cv::Mat> clutter_pool;
  if (chips) for (int k = 0; k < 32; ++k) clutter_pool.push_back(RandomChip(chip_rng));
  Scene s;
  s.targets = targets;
  for (int f = 1; f <= kFrames; ++f) {
    FrameInput in;
    in.context.frame = f;
    in.context.t_s = (f - 1) / kFps;
    in.context.dt_s = 1 / kFps;
    in.context.image_width_px = kWidth;
    in.context.image_height_px = kHeight;
    std::vector<int> truth;
    for (int i = 0; i < targets; ++i) {
      Target& t = ts[i];
      t.cx += t.vx;
      t.cy += t.vy;
      if (t.cx < 50 || t.cx > kWidth - 50) t.vx = -t.vx;
      if (t.cy < 50 || t.cy > kHeight - 50) t.vy = -t.vy;
      if (u01(rng) >= kPd) continue;
      Observation o;
      o.detection.frame = f;
      o.detection.box = {t.cx + noise(rng) - t.w / 2, t.cy + noise(rng) - t.h / 2, t.w, t.h};
      if (chips) o.chip = t.looks[f % 3];
      in.observations.push_back(o);
      truth.push_back(i);
    }
    for (int k = 0; k < clutter; ++k) {
      Observation o;
      o.detection.frame = f;
      const double w = uw(rng);
      o.detection.box = {ux(rng) - w / 2, uy(rng) - w, w, 1.5 * w};
      if (chips) o.chip = clutter_pool[(f * 7 + k) % clutter_pool.size()];
      in.observations.push_back(o);
      truth.push_back(-1);
    }
    // As SequenceReader does: each observation knows its index (comparators' per-frame caches).
    for (size_t j = 0; j < in.observations.size(); ++j) in.observations[j].index = static_cast<int>(j);
    s.frames.push_back(std::move(in));
    s.truth.push_back(std::move(truth));
  }
  return s;
}

const Scene& CachedScene(int targets, int clutter, bool chips) {
  static std::map<std::tuple<int, int, bool>, Scene> cache;
  auto key = std::make_tuple(targets, clutter, chips);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, MakeScene(targets, clutter, chips)).first;
  return it->second;
}

// Identity quality from exact box matches (outputs are detection boxes).
void IdentityCounters(const Scene& scene, const std::vector<TrackBox>& rows,
                      benchmark::State& state) {
  std::map<int, std::map<int, int>> ids_of_target;  // target -> id -> rows
  for (const TrackBox& r : rows) {
    const FrameInput& f = scene.frames[r.frame - 1];
    for (size_t j = 0; j < f.observations.size(); ++j) {
      const BoundingBox& b = f.observations[j].detection.box;
      if (b.x_px == r.box.x_px && b.y_px == r.box.y_px && b.w_px == r.box.w_px) {
        const int t = scene.truth[r.frame - 1][j];
        if (t >= 0) ++ids_of_target[t][r.id];
        break;
      }
    }
  }
  double ids = 0, majority = 0, total = 0;
  for (const auto& [t, m] : ids_of_target) {
    ids += m.size();
    int best = 0;
    for (const auto& [id, n] : m) {
      best = std::max(best, n);
      total += n;
    }
    majority += best;
  }
  state.counters["ids_per_target"] = scene.targets > 0 ? ids / scene.targets : 0;
  state.counters["purity"] = total > 0 ? majority / total : 0;
}

std::unique_ptr<SignatureComparator> MakeScorer(bool ssd) {
  if (!ssd) return std::make_unique<PixelEkfComparator>();
  return MakeKinematicVisualFuser(std::make_unique<PixelEkfComparator>(),
                                  std::make_unique<SsdComparator>());
}

void RunAssociator(benchmark::State& state, const Scene& scene,
                   const std::function<std::unique_ptr<Associator>()>& make) {
  std::vector<TrackBox> rows;
  std::map<std::string, double> stats;
  for (auto _ : state) {
    auto a = make();
    for (const FrameInput& f : scene.frames) a->ProcessFrame(f);
    rows = a->Finish();
    stats = a->Stats();
    benchmark::DoNotOptimize(rows.data());
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(kFrames) * state.iterations(), benchmark::Counter::kIsRate);
  if (stats.count("hypotheses_mean")) {
    state.counters["hyp_mean"] = stats.at("hypotheses_mean");
    state.counters["fallbacks"] = stats.at("mwis_fallbacks");
    state.counters["solver_nodes_per_frame"] = stats.at("solver_nodes") / std::max(1.0, stats.at("frames"));
    state.counters["solver_time_max_ms"] = stats.at("solver_time_max_ms");
  }
  IdentityCounters(scene, rows, state);
}

// Args: targets, clutter per frame, N-scan depth, SSD (0/1).
void BM_Mht(benchmark::State& state) {
  const int targets = state.range(0), clutter = state.range(1), n_scan = state.range(2);
  const bool ssd = state.range(3) != 0;
  const Scene& scene = CachedScene(targets, clutter, ssd);
  mht::MhtOptions o;
  o.n_scan = n_scan;
  // Default solver budgets (MhtOptions: 5000 nodes per frame, no wall-clock budget): what users
  // get; "fallbacks" says when the budget tripped.
  RunAssociator(state, scene, [&] { return mht::MakeMhtAssociator(o, MakeScorer(ssd)); });
}

void BM_Greedy(benchmark::State& state) {
  const int targets = state.range(0), clutter = state.range(1);
  const bool ssd = state.range(3) != 0;
  const Scene& scene = CachedScene(targets, clutter, ssd);
  RunAssociator(state, scene, [&] { return MakeGreedyAssociator(GreedyOptions{}, MakeScorer(ssd)); });
}

void MhtArgs(benchmark::internal::Benchmark* b) {
  for (int ssd : {1, 0})
    for (int n : {1, 3, 5})
      for (int clutter : {0, 20})
        for (int targets : {1, 10, 50, 100}) b->Args({targets, clutter, n, ssd});
}
void GreedyArgs(benchmark::internal::Benchmark* b) {
  for (int ssd : {0, 1})
    for (int clutter : {0, 20})
      for (int targets : {1, 10, 50, 100}) b->Args({targets, clutter, 0, ssd});
}

BENCHMARK(BM_Greedy)->Apply(GreedyArgs)->ArgNames({"targets", "clutter", "n", "ssd"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Mht)->Apply(MhtArgs)->ArgNames({"targets", "clutter", "n", "ssd"})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skytrack::tracker
