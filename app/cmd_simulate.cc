// skytrack simulate SCENARIO --out SEQ [--seed N] [--frames N] [--no-images]
//                    [--renderer osmesa|egl] [--width W --height H] [--commands commands.csv]
// Writes a MOTChallenge sequence directory (docs/sequence.md) from a scenario file.
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <string>

#include "app/commands.h"
#include "core/error.h"
#include "core/mot_io.h"
#include "core/progress.h"
#include "scenario/load.h"
#include "sim/flight/commands.h"
#include "sim/pipeline/simulator.h"

namespace skytrack::app {
namespace {

struct SimulateArgs {
  std::string scenario_path;
  std::string out_dir;
  int64_t seed = -1;
  int frames = 0;
  bool no_images = false;
  bool quiet = false;
  std::string renderer = "osmesa";
  int width_px = 0, height_px = 0;
  std::string commands;
};

void RunSimulate(const SimulateArgs& a) {
  const scenario::Scenario sc = scenario::LoadScenario(a.scenario_path);
  sim::pipeline::SimulateOptions o;
  if (a.seed >= 0) o.seed = uint64_t(a.seed);
  if (a.frames != 0) o.frames = a.frames;
  if (a.width_px != 0) o.width_px = a.width_px;
  if (a.height_px != 0) o.height_px = a.height_px;
  o.write_images = !a.no_images;
  // A closed-loop run's commands replayed open loop (docs/closed_loop.md "Replay").
  if (!a.commands.empty())
    for (const sim::flight::CommandRow& r : sim::flight::ReadCommands(a.commands))
      o.commands.push_back(r.command);
  const auto backend = sim::render::ParseRenderBackend(a.renderer);
  if (!backend)
    throw InputError({"--renderer", 0, 0}, "--renderer", a.renderer, "must be osmesa or egl");
  o.backend = *backend;
  auto progress = std::make_shared<Progress>("simulate", "frames", ProgressStyleFor(a.quiet));
  o.progress = [progress](int k, int n) { progress->Update(k, n); };
  const sim::pipeline::SimulateSummary s = sim::pipeline::SimulateToDirectory(sc, o, a.out_dir);
  std::cout << "wrote " << a.out_dir << ": " << s.frames << " frames, " << s.gt_rows
            << " gt rows, " << s.det_rows << " detections" << (a.no_images ? " (no images)" : "")
            << "\n";
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate a scenario into a MOTChallenge sequence directory: seqinfo.ini, img1/*.jpg, "
      "gt/gt.txt, det/det.txt, metadata.csv, scenario.resolved.yaml. The same scenario and seed "
      "give byte-identical files.");
  cmd->add_option("scenario", args->scenario_path, "scenario YAML file")->required();
  cmd->add_option("--out", args->out_dir, "sequence directory to write (created if needed)")
      ->required();
  cmd->add_option("--seed", args->seed, "random seed (replaces the scenario's seed)")
      ->check(IntegerIn(0, std::numeric_limits<int64_t>::max()));
  cmd->add_option("--frames", args->frames, "number of frames (replaces frame_count)")
      ->check(IntegerIn(1, kMaxSequenceFrames));
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr (default: a bar on a terminal, "
                                        "a line per tenth otherwise)");
  cmd->add_flag("--no-images", args->no_images,
                "skip the colour pass and the JPEGs (truth, detections and metadata still written)");
  cmd->add_option("--renderer", args->renderer, "rendering backend: osmesa (default) or egl")
      ->check(CLI::IsMember({"osmesa", "egl"}));
  cmd->add_option("--width", args->width_px, "image width in pixels (replaces image.width_px)")
      ->check(IntegerIn(16, 8192));
  cmd->add_option("--height", args->height_px, "image height in pixels (replaces image.height_px)")
      ->check(IntegerIn(16, 8192));
  cmd->add_option("--commands", args->commands,
                  "a closed-loop run's commands.csv, replayed open loop (gimbal mode track only): "
                  "the frames come out byte for byte as that run's");
  cmd->callback([args] { RunSimulate(*args); });
}

}  // namespace skytrack::app
