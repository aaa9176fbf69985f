// skytrack calibrate-fuser: the adaptive fuser's weights for one configuration, fitted on a
// tracklet dataset (learn/fuser_calibration.h; docs/trackers.md "Adaptive fusion").
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "core/file_io.h"
#include "learn/fuser_calibration.h"

namespace skytrack::app {
namespace {

struct CalibrateFuserArgs {
  learn::FuserCalibrationOptions options;
  std::string out;
  std::string command;
};

void RunCalibrateFuser(const CalibrateFuserArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  learn::FuserCalibrationOptions o = a.options;
  o.progress = ProgressWanted();
  const learn::FuserCalibrationResult r = learn::CalibrateFuser(o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json card;
  card["calibrate_command"] = a.command;
  card["dataset"] = ReadDatasetManifest(o.data_dir);
  if (const std::string c = TrackletDatasetCommand(o.data_dir, card["dataset"]); !c.empty())
    card["dataset_command"] = c;
  card["time_s"] = std::round(seconds * 10) / 10;
  card["machine"] = "2 cores, no GPU";
  WriteFileAtomically(a.out, learn::FuserCalibrationJson(o, r, card).dump(2) + '\n');
  std::cout << std::fixed << std::setprecision(3) << o.configuration << ": kinematic";
  for (double k : r.weights.kinematic()) std::cout << ' ' << k;
  std::cout << ", visual";
  for (double v : r.weights.visual()) std::cout << ' ' << v;
  std::cout << "\nheld out: " << r.held_out.same << " same and " << r.held_out.other
            << " other pairs in the gate, AUC 50/50 " << r.held_out.auc_fixed << ", adaptive "
            << r.held_out.auc_adaptive << "\nwrote " << a.out << '\n';
}

}  // namespace

void AddCalibrateFuserCommand(CLI::App& app) {
  auto a = std::make_shared<CalibrateFuserArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate-fuser",
      "Fit the adaptive fuser's weights (kinematic and visual weight per pair from its box "
      "height, frames since the last detection and the camera's turn) for one configuration's "
      "parts on a tracklet dataset made with --images (train and validation sequences; figures "
      "on its test split) and write the weights file the adaptive-fuser part reads.");
  cmd->add_option("--data", a->options.data_dir, "tracklet dataset folder (skytrack dataset tracklets --images)")
      ->required();
  cmd->add_option("--out", a->out, "the weights file to write (JSON)")->required();
  cmd->add_option("--configuration", a->options.configuration,
                  "the configuration whose kinematic and visual parts are fused")
      ->capture_default_str();
  cmd->add_option("--models", a->options.models_dir, "models directory (default: the source tree's models/)");
  cmd->add_option("--seed", a->options.seed, "seed of the dropped detections and the other pairs drawn")
      ->capture_default_str();
  cmd->add_option("--drop-probability", a->options.drop_probability,
                  "share of an entity's detections withheld (gaps since the last detection)")
      ->check(NumberIn(0, 0.9))->capture_default_str();
  cmd->add_option("--max-misses", a->options.max_misses, "longest gap followed (frames)")
      ->check(NumberIn(0, 100))->capture_default_str();
  cmd->add_option("--max-others", a->options.max_others, "other detections compared per entity and frame")
      ->check(NumberIn(1, 1000))->capture_default_str();
  cmd->callback([a] {
    std::ostringstream c;
    c << "skytrack calibrate-fuser --data " << a->options.data_dir << " --configuration "
      << a->options.configuration << " --out " << a->out << " --seed " << a->options.seed
      << " --drop-probability " << a->options.drop_probability << " --max-misses "
      << a->options.max_misses << " --max-others " << a->options.max_others;
    a->command = c.str();
    RunCalibrateFuser(*a);
  });
}

}  // namespace skytrack::app
