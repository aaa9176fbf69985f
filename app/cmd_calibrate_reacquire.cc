// skytrack calibrate-reacquire: the appearance maps and thresholds of re-acquisition, fitted on a
// tracklet dataset (learn/reacquire_calibration.h; docs/trackers.md "Re-acquisition").
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "core/error.h"
#include "core/file_io.h"
#include "learn/reacquire_calibration.h"

namespace skytrack::app {
namespace {

struct CalibrateArgs {
  learn::ReacquireCalibrationOptions options;
  std::string out;
  std::string command;
};

void RunCalibrate(const CalibrateArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  learn::ReacquireCalibrationOptions o = a.options;
  o.progress = ProgressWanted();
  const learn::ReacquireCalibrationResult r = learn::CalibrateReacquire(o);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json card;
  card["calibrate_command"] = a.command;
  card["dataset"] = ReadDatasetManifest(o.data_dir);
  // The command that remakes the dataset, from its manifest's options.
  if (const std::string c = TrackletDatasetCommand(o.data_dir, card["dataset"]); !c.empty())
    card["dataset_command"] = c;
  card["time_s"] = std::round(seconds * 10) / 10;
  card["machine"] = "2 cores, no GPU";
  WriteFileAtomically(a.out, learn::ReacquireCalibrationJson(o, r, card).dump(2) + '\n');
  std::cout << std::fixed << std::setprecision(3);
  for (const auto& [name, f] : r.held_out) {
    std::cout << name << ": llr = " << r.a.at(name) << " + " << r.b.at(name)
              << " d, threshold " << r.threshold.at(name) << ", margin " << r.margin.at(name) << "; held out: " << f.replay.correct
              << " right, " << f.replay.swapped << " swapped, " << f.replay.new_taken
              << " taken by new targets, of " << f.replay.returning << " returning and "
              << f.replay.new_targets << " new (precision " << f.replay.precision << ", recall "
              << f.replay.recall << "); pair AUC appearance " << f.auc_appearance << ", total "
              << f.auc_total << '\n';
  }
  std::cout << "wrote " << a.out << '\n';
}

}  // namespace

void AddCalibrateReacquireCommand(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate-reacquire",
      "Fit re-acquisition's appearance maps (llr = a + b * distance) and thresholds per visual "
      "part on a tracklet dataset made with --images (train and validation sequences; figures "
      "on its test split) and write the calibration file the reacquire part reads.");
  cmd->add_option("--data", a->options.data_dir, "tracklet dataset folder (skytrack dataset tracklets --images)")
      ->required();
  cmd->add_option("--out", a->out, "the calibration file to write (JSON)")->required();
  cmd->add_option("--models", a->options.models_dir, "models directory (default: the source tree's models/)");
  cmd->add_option("--appearance", a->options.appearances, "visual parts to calibrate")
      ->capture_default_str();
  cmd->add_option("--seed", a->options.seed, "seed of the gaps drawn")->capture_default_str();
  cmd->add_option("--min-precision", a->options.min_precision,
                  "share of the fit events' re-acquisitions that must be right")
      ->check(NumberIn(0.5, 1))->capture_default_str();
  cmd->add_option("--min-gap", a->options.min_gap_s, "shortest absence drawn (s)")
      ->check(NumberIn(0.1, 600))->capture_default_str();
  cmd->add_option("--max-gap", a->options.max_gap_s, "longest absence drawn (s)")
      ->check(NumberIn(0.1, 600))->capture_default_str();
  cmd->callback([a, cmd] {
    if (a->options.max_gap_s < a->options.min_gap_s)
      throw InputError({"--max-gap", 0, 0}, "--max-gap", std::to_string(a->options.max_gap_s),
                       "must be >= --min-gap");
    std::ostringstream c;
    c << "skytrack calibrate-reacquire --data " << a->options.data_dir << " --out " << a->out
      << " --seed " << a->options.seed << " --min-precision " << a->options.min_precision
      << " --min-gap " << a->options.min_gap_s << " --max-gap " << a->options.max_gap_s;
    (void)cmd;
    a->command = c.str();
    RunCalibrate(*a);
  });
}

}  // namespace skytrack::app
