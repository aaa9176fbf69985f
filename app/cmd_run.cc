// skytrack run SCENARIO [--trackers A,B,...] --out DIR: simulate once, track with each
// configuration, score each, print the table, write DIR/scores.json.
// skytrack regress --baseline FILE SCENARIO... [--update]: the scenario regression check.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include "app/commands.h"
#include "app/tracker_setup.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "experiment/experiment.h"
#include "experiment/regress.h"
#include "experiment/seeds.h"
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
  std::string seeds;  // --seeds LIST; empty: one run
  bool quiet = false;
  eval::ScorecardOptions scorecard;
  TrackerSetupArgs setup;
};

experiment::RunOptions ToOptions(const RunArgs& a) {
  experiment::RunOptions o;
  o.trackers = a.trackers;
  if (a.width > 0) o.width_px = a.width;
  if (a.height > 0) o.height_px = a.height;
  if (a.frames > 0) o.frames = a.frames;
  if (a.seed >= 0) o.seed = static_cast<uint64_t>(a.seed);
  o.quiet = a.quiet;
  o.scorecard = a.scorecard;
  o.tracker_setup = ToTrackerSetup(a.setup);  // --tracker-file, then --set; --models
  return o;
}

void RunCommand(const RunArgs& a) {
  std::vector<uint64_t> seeds;
  if (!a.seeds.empty()) {
    seeds = experiment::ParseSeeds(a.seeds);
    if (a.seed >= 0)
      throw InputError(SourceLocation{}, "--seed", std::to_string(a.seed),
                       "give either --seed or --seeds, not both");
  }
  const scenario::Scenario s = scenario::LoadScenario(a.scenario);
  if (!seeds.empty()) {
    const experiment::SeedRunReport report = experiment::RunSeeds(s, ToOptions(a), seeds, a.out);
    experiment::PrintSeedTable(std::cout, report);
    std::cout << "wrote " << (std::filesystem::path(a.out) / "scores.json").string()
              << " (each seed's run in " << (std::filesystem::path(a.out) / "seeds").string() << "/SEED)\n";
    return;
  }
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
  double margin = -1;  // < 0: not given
  std::string seeds;   // --seeds LIST (with --update)
  std::string floors;  // --floors FILE
  std::string table;   // --table FILE.md
  bool quiet = false;
  TrackerSetupArgs setup;
};

void RegressCommand(const RegressArgs& a) {
  std::vector<scenario::Scenario> scenarios;
  for (const std::string& path : a.scenarios) scenarios.push_back(scenario::LoadScenario(path));
  experiment::RegressOptions o;
  o.baseline_path = a.baseline;
  o.out_dir = a.out;
  o.update = a.update;
  if (a.width > 0) o.width_px = a.width;
  if (a.height > 0) o.height_px = a.height;
  if (a.margin >= 0) o.margin = a.margin;
  o.quiet = a.quiet;
  o.tracker_setup = ToTrackerSetup(a.setup);
  if (!a.seeds.empty()) o.seeds = experiment::ParseSeeds(a.seeds);
  o.floors_path = a.floors;
  if (!a.update && (o.width_px || o.height_px || o.margin))
    throw InputError("skytrack regress", "--width, --height and --margin are only for --update "
                                         "(a check runs at the baseline's own resolution)");
  const experiment::RegressResult r = experiment::Regress(scenarios, o);
  for (const auto& report : r.reports) experiment::PrintScoreTable(std::cout, report);
  for (const auto& report : r.seed_reports) experiment::PrintSeedTable(std::cout, report);
  if (!a.table.empty()) {
    WriteFileAtomically(a.table, experiment::HeadlineTable(r));
    std::cout << "regress: wrote the headline table " << a.table << '\n';
  }
  for (const auto& [scenario, configuration] : r.not_in_baseline)
    std::cout << "regress: " << scenario << ": " << configuration
              << ": not in baseline (not checked; add it with --update)\n";
  if (a.update && r.failures.empty()) {
    std::cout << "regress: baseline written: " << a.baseline << '\n';
    return;
  }
  if (r.failures.empty()) {
    std::cout << "regress: every score within " << r.baseline["margin"].get<double>()
              << (r.baseline.contains("seeds") ? " (or the baseline's 95 % interval over its seeds)" : "")
              << " of its baseline" << (a.floors.empty() ? "" : ", and none below its floor") << '\n';
    return;
  }
  if (a.update) std::cerr << "regress: baseline NOT written: a score fell below its floor\n";
  for (const auto& f : r.failures) {
    std::cerr << "regress: " << f.scenario << ": ";
    if (!f.configuration.empty()) std::cerr << f.configuration << ": ";
    if (!f.metric.empty()) std::cerr << f.metric << ": ";
    std::cerr << f.message << '\n';
  }
  throw CLI::RuntimeError("regress: " + std::to_string(r.failures.size()) + " failure(s)", 1);
}

}  // namespace

void AddRunCommand(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* run = app.add_subcommand(
      "run", "Simulate a scenario once, run each tracker configuration on it, score each "
             "(EAO oUID/aUID, HOTA, IDF1, MOTA, IDSW, frames/s; per class; the per-event "
             "scorecard of sequence/events.csv) and write DIR/scores.json");
  run->add_option("scenario", args->scenario, "Scenario YAML file")->required();
  run->add_option("--trackers", args->trackers,
                  "Comma-separated configurations (default: all registered)")
      ->delimiter(',');
  run->add_option("--out", args->out, "Output folder (sequence/, tracks/, scores.json, "
                                      "timings.json, and run.json last: "
                                      "a folder without it is incomplete; docs/outputs.md)")
      ->required();
  run->add_flag("--quiet", args->quiet, "No progress on stderr (default: a bar on a terminal, a "
                                       "line per tenth otherwise)");
  run->add_option("--width", args->width, "Override the image width (px)")->check(IntegerIn(16, 8192));
  run->add_option("--height", args->height, "Override the image height (px)")->check(IntegerIn(16, 8192));
  run->add_option("--frames", args->frames, "Simulate only the first N frames")
      ->check(IntegerIn(1, kMaxSequenceFrames));
  run->add_option("--seed", args->seed, "Override the scenario seed")
      ->check(IntegerIn(0, std::numeric_limits<long long>::max()));
  run->add_option("--seeds", args->seeds,
                  "Run once per scenario seed (e.g. 1-10 or 1,3,5) into DIR/seeds/SEED and report "
                  "each score as the mean with its 95 % interval (DIR/scores.json); not with --seed");
  run->add_option("--event-look-back", args->scorecard.look_back_frames,
                  "Per-event scorecard: frames before an event searched for the entity's track id")
      ->check(IntegerIn(0, 100000))
      ->capture_default_str();
  run->add_option("--event-look-ahead", args->scorecard.look_ahead_frames,
                  "Per-event scorecard: frames after an event searched for its track id (and the "
                  "end of the window for id switches and new tracks)")
      ->check(IntegerIn(0, 100000))
      ->capture_default_str();
  AddTrackerSetupOptions(run, &args->setup,
                         "applies to every configuration that has the part; each part must be in one");
  run->callback([args] { RunCommand(*args); });

  auto rargs = std::make_shared<RegressArgs>();
  CLI::App* reg = app.add_subcommand(
      "regress", "Scenario regression: run each scenario's baseline configurations end to end "
                 "at the baseline's reduced resolution and fail (exit 1) when a score falls more "
                 "than the baseline's margin below its baseline; a registered configuration the "
                 "baseline lacks is reported as not in baseline. --update runs every registered "
                 "configuration and writes its scores into the baseline, keeping other entries");
  reg->add_option("scenarios", rargs->scenarios, "Scenario YAML files")->required();
  reg->add_option("--baseline", rargs->baseline, "Baseline JSON file")->required();
  reg->add_option("--out", rargs->out, "Folder for the runs' outputs")->capture_default_str();
  reg->add_flag("--update", rargs->update, "Write this run's scores into the baseline");
  reg->add_flag("--quiet", rargs->quiet, "No progress on stderr (as run)");
  reg->add_option("--width", rargs->width,
                  "With --update: image width to record (required for a new baseline)")
      ->check(IntegerIn(16, 8192));
  reg->add_option("--height", rargs->height,
                  "With --update: image height to record (required for a new baseline)")
      ->check(IntegerIn(16, 8192));
  reg->add_option("--margin", rargs->margin,
                  "With --update: allowed drop below baseline (default: the file's, else 0.02)")
      ->check(NumberIn(0, 1));
  reg->add_option("--seeds", rargs->seeds,
                  "With --update: the scenario seeds to record (e.g. 1-5); each score becomes the "
                  "mean over them with its 95 % interval, and a check fails only when the mean over "
                  "the same seeds is more than max(margin, interval) below it")
      ;
  reg->add_option("--floors", rargs->floors,
                  "Floors file (tests/scenarios/floors.json): fail (exit 1) when a score of a "
                  "scenario that ran is below its floor; with --update nothing is written then")
      ;
  reg->add_option("--table", rargs->table,
                  "Write the headline table (a row per configuration, a column per scenario: EAO "
                  "oUID with HOTA and IDF1, mean +- 95 % interval over the seeds) as Markdown");
  AddTrackerSetupOptions(reg, &rargs->setup,
                         "check mode only: the baseline's configurations run with them; each "
                         "part must be in one");
  reg->callback([rargs] { RegressCommand(*rargs); });
}

}  // namespace skytrack::app
