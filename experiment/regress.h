#pragma once
// The scenario regression behind `skytrack regress` and tests/scenarios/: run each scenario's
// baseline configurations end to end and compare their scores with the committed baseline (one
// run, or the mean over several scenario seeds with its 95 % interval), and check the headline
// figures against their floors.
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/experiment.h"
#include "experiment/seeds.h"
#include "scenario/scenario.h"

namespace skytrack::experiment {

// ---- Scenario regression (tests/scenarios/) ----
// The scores compared against the baseline: higher is better for each.
const std::vector<std::string>& RegressionMetrics();
// A closed-loop scenario's entries also hold the loop's time on target (compared the same way).
inline constexpr const char* kClosedLoopMetric = "time_on_target";

// One regression finding: `metric` of `configuration` on `scenario` fell more than the margin
// below its baseline (or the baseline has no entry for it).
struct RegressionFailure {
  std::string scenario, configuration, metric;
  double baseline = 0, measured = 0;
  std::string message;
};

// Baseline file layout: {"margin": M, "width_px": W, "height_px": H,
//   "scenarios": {SCENARIO: {CONFIGURATION: {METRIC: value}}}}; with several scenario seeds
// also "seeds": [S, ...] and each METRIC {"mean": M, "ci95": H, "values": [one per seed]}: a
// check then fails only when the mean over the same seeds is more than max(margin, ci95)
// below the baseline's mean (experiment/seeds.h).
nlohmann::json BaselineEntry(const RunReport& report);
std::vector<RegressionFailure> CompareToBaseline(const RunReport& report,
                                                 const nlohmann::json& baseline);
// The same for a baseline with seeds: the report's seeds must be the baseline's.
nlohmann::json SeedBaselineEntry(const SeedRunReport& report);
std::vector<RegressionFailure> CompareSeedsToBaseline(const SeedRunReport& report,
                                                      const nlohmann::json& baseline);

// The measured score of each configuration and regression metric (the mean over the seeds).
using MeasuredScores = std::map<std::string, std::map<std::string, double>>;
MeasuredScores ScoresOf(const RunReport& report);
MeasuredScores ScoresOf(const SeedRunReport& report);
// Every floor of `scenario` against `measured`: a score below its floor, or a floor of a
// configuration or metric that was not measured, is a failure (`file` named in the message).
std::vector<RegressionFailure> CheckFloors(const std::string& scenario, const MeasuredScores& measured,
                                           const nlohmann::json& floors, const std::string& file);

// Checks the baseline layout strictly: exactly the four top-level keys, margin a number in
// [0, 1], width_px/height_px integers in [16, 8192], every configuration holding every
// RegressionMetrics() value as a finite number and nothing else. Throws InputError
// "FILE: error: KEY.PATH: VALUE: RULE" (e.g. scenarios.S.mht-ekf.HOTA: "high": must be a number).
void ValidateBaseline(const nlohmann::json& baseline, const std::string& file);
// Parses and validates a baseline file (InputError naming the file on any problem).
nlohmann::json ReadBaseline(const std::string& path);

struct RegressOptions {
  std::string baseline_path;
  std::string out_dir = "runs/regress";  // runs go to OUT/SCENARIO_NAME
  // Rewrite the baseline from this run: every registered configuration of each scenario is run
  // and its entry replaced; other entries (configurations or scenarios not run) are kept.
  // Without an existing file, or with a width/height other than the file's (a fresh baseline),
  // width_px and height_px are required.
  bool update = false;
  std::optional<int> width_px, height_px;
  std::optional<double> margin;          // with update: replaces the margin (default 0.02)
  bool quiet = false;
  // Check mode only: the configurations run with these settings (--tracker-file, --set,
  // --models) and are compared with the baseline of the registered ones; with update it must be
  // empty (a baseline records the configurations as registered), else InputError.
  tracker::TrackerSetup tracker_setup;
  // With update: the scenario seeds to record (empty: the baseline's, else each scenario's own
  // seed, one run). A check always runs the baseline's seeds. Seeds other than the baseline's
  // start a fresh baseline, as a new resolution does.
  std::vector<uint64_t> seeds;
  // A floors file (tests/scenarios/floors.json, ReadFloors): every floor of a scenario that ran
  // is checked against the measured score (the mean over the seeds), in check and update mode;
  // an update below a floor writes nothing.
  std::string floors_path;
};

// Floors: the headline figures that may not fall (README, models/README.md). Layout
//   {"about": TEXT, "scenarios": {SCENARIO: {CONFIGURATION: {METRIC: FLOOR}}}}
// with METRIC one of RegressionMetrics() or time_on_target and FLOOR a number in [0, 1].
// Strict: InputError "FILE: error: KEY.PATH: VALUE: RULE".
nlohmann::json ReadFloors(const std::string& path);
void ValidateFloors(const nlohmann::json& floors, const std::string& file);

struct RegressResult {
  std::vector<RunReport> reports;        // one per scenario that ran (one seed)
  // A baseline with seeds: one per scenario that ran, each seed's RunReport inside.
  std::vector<SeedRunReport> seed_reports;
  std::vector<RegressionFailure> failures;
  // Registered configurations the baseline has no entry for (check mode): reported, not run,
  // not a failure. Pairs of (scenario, configuration).
  std::vector<std::pair<std::string, std::string>> not_in_baseline;
  nlohmann::json baseline;               // the baseline checked against, or as written (update)
};

// The headline table of a regression run (models/README.md, "The paper's seven rows"): a row per
// configuration, a column per scenario, each cell "EAO_oUID (HOTA h, IDF1 i)", as mean +- 95 %
// interval over the seeds for a seeded baseline; Markdown.
std::string HeadlineTable(const RegressResult& result);

// The scenario regression. Check mode runs, for each scenario, the configurations its baseline
// entry holds (at the baseline's resolution) and compares; a scenario missing from the baseline
// and a baseline configuration that is not registered are failures. Bad baseline: InputError.
RegressResult Regress(const std::vector<scenario::Scenario>& scenarios, const RegressOptions& options);

}  // namespace skytrack::experiment
