// Speed of the re-identification networks (Release, one libtorch thread): embedding time per chip
// at batch 1 and 16, training chips/s (rate over CPU time), for plain and attention; tracker
// frames/s of mht-ekf-siamese and mht-ekf-siamese-attn at 10 targets against mht-ekf-ssd. A small
// dataset is simulated once into the temp folder.
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <unistd.h>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "experiment/experiment.h"
#include "learn/reid_dataset.h"
#include "scenario/load.h"
#include "tracker/learned/deepekf.h"
#include "tracker/learned/learned_parts.h"
#include "tracker/learned/siamese.h"
#include "learn/train.h"
#include "tracker/learned/embedder.h"
#include "tracker/observation.h"

namespace {

namespace fs = std::filesystem;
using namespace skytrack;

const std::string& Data() {
  static const std::string dir = [] {
    const std::string d = (fs::temp_directory_path() / ("skytrack_bench_learn_" + std::to_string(getpid()))).string();
    learn::ReidDatasetOptions o;
    o.out_dir = d;
    o.assets_dir = SKYTRACK_SCENES_DIR;
    o.identities = 40;
    o.group_size = 5;
    o.cameras = 2;
    o.frames = 8;
    o.chips_per_camera = 4;
    o.width_px = 320;
    o.height_px = 240;
    learn::GenerateReidDataset(o);
    return d;
  }();
  return dir;
}

learn::TrainOptions Options(const std::string& arch, int steps) {
  learn::TrainOptions o;
  o.arch = arch;
  o.data_dir = Data();
  o.out_path = Data() + "/" + arch + ".pt";
  o.p = 8;
  o.k = 4;
  o.max_steps = steps;
  o.epochs = 1000;
  return o;
}

void BM_TrainChipsPerSecond(benchmark::State& state, const std::string& arch) {
  double chips = 0;
  for (auto _ : state) {
    const learn::TrainResult r = learn::TrainReid(Options(arch, 10));
    chips += r.steps * 32.0;
  }
  state.counters["chips_per_s"] = benchmark::Counter(chips, benchmark::Counter::kIsRate);
}

// The shipped model of `arch` (models/reid-ARCH.pt; "deepekf": models/deepekf-reid.pt, the
// embedding DeepEKF reads), one libtorch thread. SKYTRACK_BENCH_REID_MODEL=FILE times FILE under
// every arch's name instead (a candidate model before it ships).
void BM_EmbedPerChip(benchmark::State& state, const std::string& arch) {
  std::string model = std::string(SKYTRACK_SOURCE_DIR) + "/models/" +
                      (arch == "deepekf" ? std::string("deepekf-reid")
                                         : "reid-" + (arch == "attention" ? std::string("attn") : arch)) +
                      ".pt";
  if (const char* file = std::getenv("SKYTRACK_BENCH_REID_MODEL")) model = file;
  const auto embedder = tracker::learned::ChipEmbedder::Load(model, 1);
  const int batch = static_cast<int>(state.range(0));
  // Two batches of different chips, taken in turn: the embedder reuses a batch only when it is
  // the previous one, byte for byte.
  std::vector<cv::Mat> chips[2];
  cv::RNG rng(1);
  for (auto& set : chips)
    for (int i = 0; i < batch; ++i) {
      cv::Mat c(tracker::kChipSizePx, tracker::kChipSizePx, CV_8UC3);
      rng.fill(c, cv::RNG::UNIFORM, 0, 256);
      set.push_back(c);
    }
  int turn = 0;
  // Process CPU time per chip (the machine may be shared; wall time is in the Time column).
  const std::clock_t c0 = std::clock();
  for (auto _ : state) {
    benchmark::DoNotOptimize(embedder->Embed(chips[turn]));
    turn = 1 - turn;
  }
  const double cpu_ms = 1e3 * double(std::clock() - c0) / CLOCKS_PER_SEC;
  state.counters["cpu_ms_per_chip"] = cpu_ms / (double(state.iterations()) * batch);
  state.counters["parameters"] = embedder->parameters();
}

// Tracker frames/s (associator and comparators, chips already cut) of the learned configurations
// with the shipped models at 10 targets (bench/learn/ten_walkers.yaml, 60 frames at 1280x720),
// beside mht-ekf-ssd in the same run; ratio_* = configuration fps / mht-ekf-ssd fps.
void BM_TrackerFramesPerSecond(benchmark::State& state) {
  tracker::learned::RegisterLearnedParts();
  const std::string out = Data() + "/run";
  const scenario::Scenario sc =
      scenario::LoadScenario(std::string(SKYTRACK_SOURCE_DIR) + "/bench/learn/ten_walkers.yaml");
  experiment::RunOptions o;
  o.trackers = {"mht-ekf-ssd", "mht-ekf-siamese", "mht-ekf-siamese-attn", "mht-deepekf-ssd",
                "mht-deepekf-siamese-attn"};
  o.quiet = true;
  experiment::RunReport report;
  for (auto _ : state) report = experiment::RunScenario(sc, o, out);
  double ssd = 0;
  for (const auto& r : report.results)
    if (r.configuration == "mht-ekf-ssd") ssd = r.tracking_fps;
  for (const auto& r : report.results) {
    state.counters["fps_" + r.configuration] = r.tracking_fps;
    if (ssd > 0) state.counters["ratio_" + r.configuration] = r.tracking_fps / ssd;
  }
}

// The learned comparators' time per frame (shipped models, one libtorch thread): BeginFrame (10
// detections: chip embedding and context CNN), PredictBatch over `leaves` hypotheses (each with 16
// steps, encoded afresh: the worst case of an MHT frame where every leaf took a detection) and
// CompareBatch of every (leaf, detection) pair (all in the gate). 10 targets with MHT keep about
// 10 x max_leaves_per_tree / 2 = 80 leaves. `with_siamese`: the whole learned ensemble of
// mht-deepekf-siamese-attn, DeepEKF and siamese-attn side by side (DeepEKF embeds the chips with
// deepekf-reid.pt, the embedding it was trained with, and siamese-attn with reid-attn.pt: a
// frame's chips run through both).
// `background_patches`: siamese-attn's background cohort (each observation carries a local
// background chip, as SequenceReader cuts them; 0: the cohort off, the baseline of the same run).
void LearnedFrame(benchmark::State& state, bool with_siamese, int background_patches = 3) {
  const std::string models = std::string(SKYTRACK_SOURCE_DIR) + "/models/";
  tracker::learned::DeepEkfOptions opt;
  opt.model = models + "deepekf.pt";
  opt.reid_model = models + "deepekf-reid.pt";
  opt.gate_chi2 = 1e9;
  std::vector<std::unique_ptr<tracker::SignatureComparator>> comparators;
  comparators.push_back(std::make_unique<tracker::learned::DeepEkfComparator>(opt));
  if (with_siamese) {
    tracker::learned::SiameseOptions so;
    so.model = models + "reid-attn.pt";
    so.background_patches = background_patches;
    comparators.push_back(
        std::make_unique<tracker::learned::SiameseComparator>("siamese-attn", so));
  }
  const int leaves = int(state.range(0)), dets = 10;
  auto frame = [](int f) {
    tracker::FrameContext ctx;
    ctx.frame = f;
    ctx.t_s = (f - 1) * 0.5;
    ctx.dt_s = 0.5;
    ctx.image_width_px = 1280;
    ctx.image_height_px = 720;
    return ctx;
  };
  cv::RNG rng(1);
  auto obs = [&](int i, int index) {
    tracker::Observation o;
    o.detection.box = {100.0 + 100 * i, 300, 12, 30};
    o.chip_pixels = cv::Mat(tracker::kChipSizePx, tracker::kChipSizePx, CV_8UC3);
    rng.fill(o.chip_pixels, cv::RNG::UNIFORM, 0, 255);
    o.context_pixels = cv::Mat(tracker::kContextSizePx, tracker::kContextSizePx, CV_8UC3);
    rng.fill(o.context_pixels, cv::RNG::UNIFORM, 0, 255);
    o.background_pixels = cv::Mat(tracker::kChipSizePx, tracker::kChipSizePx, CV_8UC3);
    rng.fill(o.background_pixels, cv::RNG::UNIFORM, 0, 255);
    o.detection.score = 0.5 + 0.04 * i;
    o.index = index;
    return o;
  };
  // templates[c][l]: comparator c's state of leaf l.
  std::vector<std::vector<std::unique_ptr<tracker::SignatureState>>> templates(comparators.size());
  for (int l = 0; l < leaves; ++l) {
    std::vector<tracker::Observation> track;
    for (int f = 1; f <= 16; ++f) track.push_back(obs(l % dets, -1));
    for (size_t c = 0; c < comparators.size(); ++c) {
      auto s = comparators[c]->Initiate(track[0], frame(1));
      for (int f = 2; f <= 16; ++f) s = comparators[c]->Update(*s, track[size_t(f - 1)], frame(f));
      templates[c].push_back(std::move(s));
    }
  }
  // Two frames of different chips, taken in turn: every iteration embeds its chips (the
  // embedder reuses a batch only when it is the previous one, byte for byte).
  tracker::FrameInput frames[2];
  for (tracker::FrameInput& in : frames) {
    in.context = frame(17);
    for (int i = 0; i < dets; ++i) in.observations.push_back(obs(i, i));
  }
  int turn = 0;
  std::vector<tracker::ComparePair> pairs;
  for (int l = 0; l < leaves; ++l)
    for (int d = 0; d < dets; ++d) pairs.push_back({l, d});
  std::vector<tracker::Score> scores;
  for (auto _ : state) {
    const tracker::FrameInput& in = frames[turn];
    turn = 1 - turn;
    for (size_t c = 0; c < comparators.size(); ++c) {
      std::vector<std::unique_ptr<tracker::SignatureState>> states;
      std::vector<tracker::SignatureState*> ptrs;
      for (const auto& t : templates[c]) {
        states.push_back(t->Clone());
        ptrs.push_back(states.back().get());
      }
      comparators[c]->BeginFrame(in);
      comparators[c]->PredictBatch(ptrs, in.context);
      const std::vector<const tracker::SignatureState*> cptrs(ptrs.begin(), ptrs.end());
      comparators[c]->CompareBatch(cptrs, in.observations, pairs, in.context, &scores);
      benchmark::DoNotOptimize(scores.data());
    }
  }
  state.counters["pairs"] = double(pairs.size());
}

void BM_DeepEkfComparatorFrame(benchmark::State& state) { LearnedFrame(state, false); }
void BM_LearnedEnsembleFrame(benchmark::State& state) { LearnedFrame(state, true); }
void BM_LearnedEnsembleFrameNoCohort(benchmark::State& state) { LearnedFrame(state, true, 0); }

BENCHMARK(BM_DeepEkfComparatorFrame)->Arg(10)->Arg(80)->Arg(160)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LearnedEnsembleFrame)->Arg(10)->Arg(80)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LearnedEnsembleFrameNoCohort)->Arg(10)->Arg(80)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EmbedPerChip, plain, std::string("plain"))->Arg(1)->Arg(10)->Arg(16)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EmbedPerChip, attention, std::string("attention"))->Arg(1)->Arg(10)->Arg(16)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EmbedPerChip, deepekf, std::string("deepekf"))->Arg(1)->Arg(10)->Arg(36)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TrainChipsPerSecond, plain, std::string("plain"))->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_TrainChipsPerSecond, attention, std::string("attention"))->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_TrackerFramesPerSecond)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
