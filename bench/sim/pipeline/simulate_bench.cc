// Frames per second of the assembled simulator on the default scenario
// (scenarios/three_walkers_field.yaml, or the file in SKYTRACK_BENCH_SCENARIO) at 1280x720
// (bench/README.md), through the same SimulateToDirectory call as `skytrack simulate`:
//   jpeg_images: colour + id passes, truth, detector, metadata, JPEG encode and write;
//   no_images:   id pass, silhouettes, truth, detector, metadata (as --no-images).
// Each iteration is a whole run (renderer start-up included). Wall-clock time:
// items_per_second = frames/s.  Run: build/bench/sim/pipeline/bench_sim_pipeline
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "scenario/load.h"
#include "sim/pipeline/simulator.h"

namespace {

skytrack::scenario::Scenario DefaultScenario() {
  const char* path = std::getenv("SKYTRACK_BENCH_SCENARIO");
  return skytrack::scenario::LoadScenario(
      path ? std::string(path) : std::string(SKYTRACK_SCENARIOS_DIR) + "/three_walkers_field.yaml");
}

void BM_SimulateToDirectory(benchmark::State& state, bool images) {
  const auto sc = DefaultScenario();
  skytrack::sim::pipeline::SimulateOptions o;
  o.width_px = 1280;
  o.height_px = 720;
  o.write_images = images;
  const auto out = std::filesystem::temp_directory_path() / "skytrack_bench_sim_pipeline";
  int64_t frames = 0;
  for (auto _ : state) {
    frames += skytrack::sim::pipeline::SimulateToDirectory(sc, o, out.string()).frames;
  }
  state.SetItemsProcessed(frames);
  std::filesystem::remove_all(out);
}

// Breakdown: the frame loop alone (Simulator::Next, colour pass and effects included, no JPEG),
// per frame.
void BM_FrameLoop(benchmark::State& state, bool colour) {
  auto sc = DefaultScenario();
  sc.image = {1280, 720};
  auto sim = std::make_unique<skytrack::sim::pipeline::Simulator>(sc, colour);
  int64_t frames = 0;
  for (auto _ : state) {
    if (sim->frames_done() == sim->frame_count()) {
      state.PauseTiming();
      sim = std::make_unique<skytrack::sim::pipeline::Simulator>(sc, colour);
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(sim->Next().gt.size());
    ++frames;
  }
  state.SetItemsProcessed(frames);
}

BENCHMARK_CAPTURE(BM_FrameLoop, colour_no_jpeg, true)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_FrameLoop, ids_only, false)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_SimulateToDirectory, jpeg_images, true)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK_CAPTURE(BM_SimulateToDirectory, no_images, false)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace
