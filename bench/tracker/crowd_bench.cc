// Where the time goes under crowds and clutter: every registered configuration (the learned ones
// with the shipped models, one libtorch thread) on simulated sequences of 10 / 40 / 100 walkers
// with 0 / 10 / 30 false alarms a frame (bench/README.md, bench/tracker/README.md).
//
// Scene: the walkers on a grid over a flat field, each walking its own straight line at 0.8-1.6
// m/s, seen from a fixed-wing aircraft orbiting at 400 m range with the camera staring at the
// field's centre (1280 x 720, 2 frames/s, 20 frames); detections and the false alarms
// (`detector.clutter_per_frame`, Poisson) from the simulator's detector model. Each sequence is
// simulated once (with images, so the visual parts cut real chips) into the temp folder and
// shared by every configuration. One iteration = one RunTracker over the sequence. Counters:
//   ms_per_frame          associator and comparators alone, per frame (the goal's figure)
//   total_ms_per_frame    including reading the detections and images and cutting the chips
//   detections_per_frame  what the tracker was given
//   leaves_mean, leaves_max   MHT hypotheses (leaves) per frame
//   solver_ms_per_frame   the MHT's global hypothesis (MWIS per cluster) alone, per frame;
//                         cluster_leaves_max its largest cluster; mwis_fallbacks the clusters
//                         not proved optimal (above mht.exact_cluster_leaves or past the node
//                         budget: greedy + 1-swap + local search)
//   pairs_per_frame       (hypothesis, detection) pairs scored; pairs_skipped_per_frame: outside
//                         the comparator's gate; ssd_per_frame: chip SSDs computed
//   networks_per_frame    network evaluations a frame: chips embedded (siamese, deepekf),
//                         hypotheses encoded and projected (DeepEKF)
//   embedded_per_frame, encoded_per_frame   those two kinds alone
//   HOTA, IDF1, IDSW      the tracks scored against the sequence's truth (what the time buys)
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include <benchmark/benchmark.h>

#include "core/mot_io.h"
#include "eval/evaluate.h"
#include "scenario/load.h"
#include "sim/pipeline/simulator.h"
#include "tracker/configurations.h"
#include "tracker/options.h"
#include "tracker/learned/learned_parts.h"
#include "tracker/run.h"

namespace {

namespace fs = std::filesystem;
using namespace skytrack;

constexpr int kFrames = 20;

// N walkers on a grid 4 m apart, each on its own straight line (direction and speed from its
// index), shirts of varied colour.
std::string CrowdYaml(int walkers, int clutter) {
  std::ostringstream y;
  int cols = 1;
  while (cols * cols < walkers) ++cols;
  const double spacing_m = 4.0, half = 0.5 * spacing_m * (cols - 1);
  y << "name: crowd_" << walkers << "_" << clutter << "\n"
    << "origin: {latitude_deg: 51.0751, longitude_deg: -1.7953, altitude_m: 120}\n"
    << "seed: 7\nframe_rate_hz: 2\nframe_count: " << kFrames << "\n"
    << "image: {width_px: 1280, height_px: 720}\n"
    << "terrain: {kind: flat, size_m: [600, 600], colour: [0.30, 0.45, 0.20], texture: grass}\n"
    << "entities:\n";
  for (int i = 0; i < walkers; ++i) {
    const double x0 = -half + spacing_m * (i % cols), y0 = -half + spacing_m * (i / cols);
    const double angle = 2.399963 * i;  // golden angle: directions spread evenly
    const double speed = 0.8 + 0.8 * ((i * 37) % 100) / 100.0;
    const double t1 = (kFrames - 1) / 2.0 + 1;
    const double x1 = x0 + speed * t1 * std::cos(angle), y1 = y0 + speed * t1 * std::sin(angle);
    const double r = ((i * 53) % 100) / 100.0, g = ((i * 29 + 40) % 100) / 100.0,
                 b = ((i * 71 + 20) % 100) / 100.0;
    y << "  - id: w" << i << "\n    kind: walker\n"
      << "    appearance: {shirt: [" << r << ", " << g << ", " << b << "], trousers: [0.2, 0.2, 0.25], "
      << "height_m: " << 1.6 + 0.25 * ((i * 17) % 10) / 10.0 << "}\n"
      << "    waypoints:\n"
      << "      - {position_m: [" << x0 << ", " << y0 << "], t_s: 0}\n"
      << "      - {position_m: [" << x1 << ", " << y1 << "], t_s: " << t1 << "}\n";
  }
  const double hfov_deg = walkers > 40 ? 14 : (walkers > 10 ? 10 : 6);
  y << "platform: {pattern: orbit, centre_m: [0, 0], radius_m: 400, direction: counter_clockwise, "
       "altitude_m: 250, airspeed_mps: 22, max_bank_deg: 35, initial_phase_deg: 0}\n"
    << "gimbal: {mode: stare, stare_point_m: [0, 0, 0]}\n"
    << "camera: {hfov_deg: " << hfov_deg << "}\n"
    << "detector: {clutter_per_frame: " << clutter << "}\n";
  return y.str();
}

struct CrowdSequence {
  std::string dir;
  double detections_per_frame = 0;
  std::vector<GroundTruthBox> gt;
};

const CrowdSequence& Sequence(int walkers, int clutter) {
  static std::map<std::pair<int, int>, CrowdSequence> cache;
  const auto key = std::make_pair(walkers, clutter);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const std::string dir = (fs::temp_directory_path() / ("skytrack_bench_crowd_" + std::to_string(getpid())) /
                           ("w" + std::to_string(walkers) + "_c" + std::to_string(clutter)))
                              .string();
  const scenario::Scenario s = scenario::ParseScenario(CrowdYaml(walkers, clutter), "crowd_bench.yaml", SKYTRACK_SCENARIOS_DIR);
  sim::pipeline::SimulateOptions o;
  const sim::pipeline::SimulateSummary summary = sim::pipeline::SimulateToDirectory(s, o, dir);
  CrowdSequence c{dir, double(summary.det_rows) / std::max(1, summary.frames),
                  ReadGroundTruth(dir + "/gt/gt.txt")};
  return cache.emplace(key, c).first->second;
}

double Stat(const std::map<std::string, double>& s, const std::string& k) {
  const auto it = s.find(k);
  return it == s.end() ? 0 : it->second;
}

void BM_Crowd(benchmark::State& state, const std::string& configuration) {
  tracker::learned::RegisterLearnedParts();
  const int walkers = static_cast<int>(state.range(0)), clutter = static_cast<int>(state.range(1));
  const CrowdSequence& seq = Sequence(walkers, clutter);
  // SKYTRACK_BENCH_SET="PART.KEY=VALUE,..." measures a setting (as --set), applied to the
  // configurations that have its part.
  tracker::TrackerSetup setup;
  setup.skip_absent_parts = true;
  if (const char* set = std::getenv("SKYTRACK_BENCH_SET")) {
    std::stringstream list(set);
    for (std::string item; std::getline(list, item, ',');)
      if (!item.empty())
        setup.settings.push_back(tracker::ParseOptionSetting(item, {"SKYTRACK_BENCH_SET", 0, 0}));
  }
  // SKYTRACK_BENCH_MODELS=DIR reads the learned parts' models from DIR (a candidate before it
  // ships), as --models does.
  if (const char* models = std::getenv("SKYTRACK_BENCH_MODELS")) setup.models_dir = models;
  tracker::TrackerRun run;
  for (auto _ : state) run = tracker::RunTracker(configuration, seq.dir, nullptr, setup);
  const double frames = std::max(1, run.frames);
  const auto& s = run.stats;
  state.counters["ms_per_frame"] = 1000.0 * run.track_s / frames;
  state.counters["total_ms_per_frame"] = 1000.0 * (run.track_s + run.read_s) / frames;
  state.counters["detections_per_frame"] = seq.detections_per_frame;
  state.counters["leaves_mean"] = Stat(s, "hypotheses_mean");
  state.counters["leaves_max"] = Stat(s, "hypotheses_max");
  state.counters["solver_ms_per_frame"] = Stat(s, "solver_time_total_ms") / frames;
  state.counters["cluster_leaves_max"] = Stat(s, "cluster_leaves_max");
  state.counters["mwis_fallbacks"] = Stat(s, "mwis_fallbacks");
  state.counters["pairs_per_frame"] = Stat(s, "compare_calls") / frames;
  state.counters["pairs_skipped_per_frame"] = Stat(s, "compare_skipped") / frames;
  state.counters["ssd_per_frame"] = Stat(s, "ssd_computed") / frames;
  const double embedded = Stat(s, "siamese_embedded") + Stat(s, "siamese_background_embedded");
  const double encoded = Stat(s, "deepekf_encoded") + Stat(s, "deepekf_projected");
  // What the speed buys: the tracks scored against the sequence's truth.
  eval::SequenceInput in;
  in.name = configuration;
  in.gt = seq.gt;
  in.tracks = run.tracks;
  const eval::SequenceMetrics m = eval::EvaluateSequence(in);
  state.counters["HOTA"] = m.hota.HOTA();
  state.counters["IDF1"] = m.identity.idf1;
  state.counters["IDSW"] = static_cast<double>(m.clear.idsw);
  state.counters["embedded_per_frame"] = embedded / frames;
  state.counters["encoded_per_frame"] = encoded / frames;
  state.counters["networks_per_frame"] = (embedded + encoded) / frames;
}

void Register() {
  tracker::learned::RegisterLearnedParts();
  for (const std::string& name : tracker::InPaperOrder(tracker::ListConfigurations()))
    benchmark::RegisterBenchmark(("BM_Crowd/" + name).c_str(), BM_Crowd, name)
        ->ArgsProduct({{10, 40, 100}, {0, 10, 30}})
        ->ArgNames({"targets", "false_alarms"})
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond);
}

const int kRegistered = (Register(), 0);

}  // namespace
