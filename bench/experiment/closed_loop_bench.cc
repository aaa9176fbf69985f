// The closed loop's cost per frame against the open loop's on the same frames: the closed loop
// (experiment/closed_loop.h: simulate, encode, track, control, write) beside the open-loop
// simulate + track of exactly those frames (its commands.csv replayed by the simulator into a
// sequence folder, then the tracker run over it). items_per_second = frames/s; the ratio of the
// two in the same run is what bench/README.md reports. Scenario: SKYTRACK_BENCH_SCENARIO or
// scenarios/closed_loop/road_zoom.yaml, 640 x 360; configuration SKYTRACK_BENCH_TRACKER or
// mht-geoekf-ssd.
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "experiment/closed_loop.h"
#include "scenario/load.h"
#include "sim/flight/commands.h"
#include "sim/pipeline/simulator.h"
#include "tracker/run.h"

namespace skytrack {
namespace {
namespace fs = std::filesystem;

std::string Env(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

scenario::Scenario BenchScenario() {
  sim::pipeline::SimulateOptions o;
  o.width_px = 640;
  o.height_px = 360;
  return sim::pipeline::ApplyOverrides(
      scenario::LoadScenario(Env("SKYTRACK_BENCH_SCENARIO", std::string(SKYTRACK_SCENARIOS_DIR) +
                                                                "/closed_loop/road_zoom.yaml")),
      o);
}

const std::string& Tracker() {
  static const std::string t = Env("SKYTRACK_BENCH_TRACKER", "mht-geoekf-ssd");
  return t;
}

// CPU time of the whole process (every thread: the renderer's, the JPEG writer's), seconds.
double ProcessCpuS() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

fs::path Scratch(const std::string& name) {
  return fs::temp_directory_path() / ("skytrack_bench_closed_loop_" + name);
}

void BM_ClosedLoopFrame(benchmark::State& state) {
  const scenario::Scenario sc = BenchScenario();
  const double cpu0 = ProcessCpuS();
  double sim_s = 0, enc_s = 0, track_s = 0, ctl_s = 0;
  for (auto _ : state) {
    const auto run = experiment::RunClosedLoop(sc, Tracker(), {}, Scratch("closed").string());
    sim_s += run.simulate_s;
    enc_s += run.encode_s;
    track_s += run.track_s;
    ctl_s += run.control_s;
  }
  const double n = double(state.iterations() * sc.frame_count);
  state.counters["simulate_ms"] = 1000 * sim_s / n;
  state.counters["encode_ms"] = 1000 * enc_s / n;
  state.counters["track_ms"] = 1000 * track_s / n;
  state.counters["control_ms"] = 1000 * ctl_s / n;
  state.SetItemsProcessed(state.iterations() * sc.frame_count);
  state.counters["process_cpu_ms_per_frame"] =
      1000.0 * (ProcessCpuS() - cpu0) / double(state.iterations() * sc.frame_count);
}
BENCHMARK(BM_ClosedLoopFrame)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_OpenLoopSimulateAndTrackFrame(benchmark::State& state) {
  const scenario::Scenario sc = BenchScenario();
  // The closed loop's own commands, so that the open loop renders and tracks the same frames.
  const auto loop = experiment::RunClosedLoop(sc, Tracker(), {}, Scratch("commands").string());
  sim::pipeline::SimulateOptions o;
  for (const auto& r : sim::flight::ReadCommands(loop.commands_file)) o.commands.push_back(r.command);
  const double cpu0 = ProcessCpuS();
  double sim_s = 0, read_s = 0, track_s = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    sim::pipeline::SimulateResolvedToDirectory(sc, o, Scratch("open").string());
    sim_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto run = tracker::RunTracker(Tracker(), Scratch("open").string());
    read_s += run.read_s;
    track_s += run.track_s;
  }
  const double n = double(state.iterations() * sc.frame_count);
  state.counters["simulate_ms"] = 1000 * sim_s / n;
  state.counters["read_ms"] = 1000 * read_s / n;
  state.counters["track_ms"] = 1000 * track_s / n;
  state.SetItemsProcessed(state.iterations() * sc.frame_count);
  state.counters["process_cpu_ms_per_frame"] =
      1000.0 * (ProcessCpuS() - cpu0) / double(state.iterations() * sc.frame_count);
}
BENCHMARK(BM_OpenLoopSimulateAndTrackFrame)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace
}  // namespace skytrack
