// skytrack run SCENARIO [--trackers A,B,...] --out DIR: simulate once, track with each
// configuration, score each, print the table, write DIR/scores.json.
// skytrack regress --baseline FILE SCENARIO... [--update]: the scenario regression check.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/commands.h"
#include "app/tracker_setup.h"
#include "core/error.h"
#include "experiment/experiment.h"
#include "scenario/load.h"
#include "tracker/configurations.h"

namespace skytrack::app {
namespace {

struct RunArgs {
  std::string scenario;
  std::vector<std::string> trackers;
  std::string out;
  int width = 0, height = 0, frames = 0;
  long long seed = -1;
  TrackerSetupArgs setup;
};

experiment::RunOptions ToOptions(const RunArgs& a) {
  experiment::RunOptions o;
  o.trackers = a.trackers;
  if (a.width > 0) o.width_px = a.width;
  if (a.height > 0) o.height_px = a.height;
  if (a.frames > 0) o.frames = a.frames;
  if (a.seed >= 0) o.seed = static_cast<uint64_t>(a.seed);
  ToTrackerSetup(a.setup);  // checks --set and --models
  o.tracker_settings = a.setup.set;
  o.models_dir = a.setup.models;
  return o;
}

void RunCommand(const RunArgs& a) {
  const scenario::Scenario s = scenario::LoadScenario(a.scenario);
  const experiment::RunReport report = experiment::RunScenario(s, ToOptions(a), a.out);
  experiment::PrintScoreTable(std::cout, report);
  std::cout << "wrote " << (std::filesystem::path(a.out) / "scores.json").string() << '\n';
}

struct RegressArgs {
  std::vector<std::string> scenarios;
  std::string baseline;
  std::string out = "runs/regress";
  bool update = false;
  int width = 0, height = 0;
  double margin = 0.02;
};

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open baseline file");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("baseline is not valid JSON: ") + e.what());
  }
}

void RegressCommand(const RegressArgs& a) {
  namespace fs = std::filesystem;
  nlohmann::json baseline;
  int width = a.width, height = a.height;
  if (!a.update) {
    baseline = ReadJson(a.baseline);
    for (const char* key : {"margin", "width_px", "height_px", "scenarios"})
      if (!baseline.contains(key))
        throw InputError(SourceLocation{a.baseline, 0, 0}, key, "", "required key missing from the baseline");
    width = baseline["width_px"].get<int>();
    height = baseline["height_px"].get<int>();
  } else {
    if (width <= 0 || height <= 0)
      throw InputError("skytrack regress", "--update needs --width and --height (the reduced resolution to record)");
    baseline = {{"margin", a.margin}, {"width_px", width}, {"height_px", height},
                {"scenarios", nlohmann::json::object()}};
  }
  std::vector<experiment::RegressionFailure> failures;
  for (const std::string& path : a.scenarios) {
    const scenario::Scenario s = scenario::LoadScenario(path);
    experiment::RunOptions o;
    o.width_px = width;
    o.height_px = height;
    const auto report = experiment::RunScenario(s, o, (fs::path(a.out) / s.name).string());
    experiment::PrintScoreTable(std::cout, report);
    if (a.update) {
      baseline["scenarios"][report.scenario_name] = experiment::BaselineEntry(report);
    } else {
      auto f = experiment::CompareToBaseline(report, baseline);
      failures.insert(failures.end(), f.begin(), f.end());
    }
  }
  if (a.update) {
    std::ofstream out(a.baseline, std::ios::binary);
    if (!out) throw InputError(a.baseline, "cannot open baseline file for writing");
    out << baseline.dump(2) << '\n';
    std::cout << "regress: baseline rewritten: " << a.baseline << '\n';
    return;
  }
  if (failures.empty()) {
    std::cout << "regress: every score within " << baseline["margin"].get<double>()
              << " of its baseline\n";
    return;
  }
  for (const auto& f : failures)
    std::cerr << "regress: " << f.scenario << ": " << f.configuration << ": " << f.metric << ": "
              << f.message << '\n';
  throw CLI::RuntimeError("regress: " + std::to_string(failures.size()) + " score(s) regressed", 1);
}

}  // namespace

void AddRunCommand(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* run = app.add_subcommand(
      "run", "Simulate a scenario once, run each tracker configuration on it, score each "
             "(EAO oUID/aUID, HOTA, IDF1, MOTA, IDSW, frames/s) and write DIR/scores.json");
  run->add_option("scenario", args->scenario, "Scenario YAML file")->required();
  run->add_option("--trackers", args->trackers,
                  "Comma-separated configurations (default: all registered)")
      ->delimiter(',');
  run->add_option("--out", args->out, "Output folder (sequence/, tracks/, scores.json, "
                                      "timings.json, scenario.resolved.yaml)")
      ->required();
  run->add_option("--width", args->width, "Override the image width (px)");
  run->add_option("--height", args->height, "Override the image height (px)");
  run->add_option("--frames", args->frames, "Simulate only the first N frames");
  run->add_option("--seed", args->seed, "Override the scenario seed");
  AddTrackerSetupOptions(run, &args->setup,
                         "applies to every configuration that has the part; each part must be in one");
  run->callback([args] { RunCommand(*args); });

  auto rargs = std::make_shared<RegressArgs>();
  CLI::App* reg = app.add_subcommand(
      "regress", "Scenario regression: run scenarios end to end at the baseline's reduced "
                 "resolution and fail (exit 1) when a score falls more than the baseline's "
                 "margin below its baseline; --update rewrites the baseline from a fresh run");
  reg->add_option("scenarios", rargs->scenarios, "Scenario YAML files")->required();
  reg->add_option("--baseline", rargs->baseline, "Baseline JSON file")->required();
  reg->add_option("--out", rargs->out, "Folder for the runs' outputs")->capture_default_str();
  reg->add_flag("--update", rargs->update, "Rewrite the baseline from this run");
  reg->add_option("--width", rargs->width, "With --update: image width to record");
  reg->add_option("--height", rargs->height, "With --update: image height to record");
  reg->add_option("--margin", rargs->margin, "With --update: allowed drop below baseline")->capture_default_str();
  reg->callback([rargs] { RegressCommand(*rargs); });
}

}  // namespace skytrack::app
