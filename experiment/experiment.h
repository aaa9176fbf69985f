#pragma once
// The end-to-end experiment behind `skytrack run` and the scenario regression tests:
// simulate a scenario once, run each tracker configuration on the sequence, score each one.
// Paper section 5 (Tables 2 and 3): one row per configuration, EAO oUID and aUID first.
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/results.h"
#include "eval/scorecard.h"
#include "experiment/closed_loop.h"
#include "scenario/scenario.h"
#include "tracker/configurations.h"

namespace skytrack::experiment {

struct RunOptions {
  std::vector<std::string> trackers;   // empty: every registered configuration
  std::optional<int> width_px, height_px, frames;  // simulation overrides (reduced-size runs)
  std::optional<uint64_t> seed;
  bool quiet = false;                  // no progress lines even on a terminal
  // What the user adds to the configurations (docs/trackers.md): the settings of --tracker-file
  // and --set in order, each with where it came from, and the models directory. Each setting
  // applies to the configurations that have its part and must be in one of them
  // (skip_absent_parts is set by RunScenario).
  tracker::TrackerSetup tracker_setup;
  eval::ScorecardOptions scorecard;    // look-back / look-ahead of the per-event scorecard
};

struct ConfigurationResult {
  std::string configuration;
  eval::SequenceMetrics metrics;       // class-agnostic (TrackEval-exact)
  eval::PerClassMetrics per_class;     // each class on its own (eval/classes.h)
  eval::Scorecard scorecard;           // per event of sequence/events.csv (eval/scorecard.h)
  double tracking_fps = 0;             // associator alone
  double total_fps = 0;                // including reading detections, images, chips
  std::string tracks_file;
  // Closed loop (gimbal mode track): the loop's metrics, and the sequence this configuration
  // saw (its own: it steered the camera).
  std::optional<ClosedLoopMetrics> closed_loop;
  std::string sequence_dir;
  double closed_loop_frame_ms = 0;     // simulate + encode + track + control, per frame
};

struct RunReport {
  std::string scenario_name;
  std::string sequence_dir;
  int frames = 0, width_px = 0, height_px = 0;
  std::vector<ConfigurationResult> results;
  // Closed loop: the oracle's metrics (the same controller on the true box).
  std::optional<ClosedLoopMetrics> oracle;
};

// The run folder's manifest, written last (docs/outputs.md "Run folder").
inline constexpr const char* kRunManifest = "run.json";

// A scenario in gimbal mode track runs closed loop (experiment/closed_loop.h, docs/closed_loop.md):
// one simulation per configuration into OUT/closed_loop/NAME/{sequence/, commands.csv}, each
// configuration scored against its own sequence, and the oracle's into OUT/closed_loop/oracle/;
// there is no OUT/sequence.
// Otherwise: simulates `scenario` into OUT/sequence (its resolved form in OUT/sequence/scenario.resolved.yaml),
// runs every requested configuration into OUT/tracks/NAME.txt, evaluates, writes OUT/scores.json
// (deterministic: metrics only), OUT/timings.json (frames/s, which vary run to run) and last
// OUT/run.json, the manifest (scenario, seed, frames, size, configurations, the tracker setup,
// files) that marks the folder complete. Before anything is written, a previous run's run.json is removed first,
// then the files it lists and this run's result files: a folder without run.json is incomplete.
// Every file is written whole (temporary name + rename).
// An unknown tracker name throws InputError listing the valid names before anything runs.
RunReport RunScenario(const scenario::Scenario& scenario, const RunOptions& options,
                      const std::string& out_dir);

// A tracker setup as recorded in run.json and a sweep's plan.json:
//   {"settings": [{"key": "mht.n_scan", "value": "5", "file": "--set" or FILE, "line": L,
//                  "column": C}, ...], "models_dir": DIR or ""}
// (settings in the order they apply; skip_absent_parts is not recorded: runs set it).
nlohmann::json TrackerSetupToJson(const tracker::TrackerSetup& setup);

// The table of the paper's Tables 2 and 3, extended: a row per configuration with EAO oUID,
// EAO aUID, HOTA, IDF1, MOTA, IDSW and tracker frames/s, each followed by a row per class; then
// the identity kept across the events, per configuration and event kind (kept / judged).
void PrintScoreTable(std::ostream& out, const RunReport& report);

// scores.json: {"scenario": ..., "frames": ..., "configurations": {NAME: {every metric,
// "per_class": ..., "scorecard": ...}}} (eval --json's layout, docs/metrics.md).
nlohmann::json ScoresToJson(const RunReport& report);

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
//   "scenarios": {SCENARIO: {CONFIGURATION: {METRIC: value}}}}.
nlohmann::json BaselineEntry(const RunReport& report);
std::vector<RegressionFailure> CompareToBaseline(const RunReport& report,
                                                 const nlohmann::json& baseline);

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
};

struct RegressResult {
  std::vector<RunReport> reports;        // one per scenario that ran
  std::vector<RegressionFailure> failures;
  // Registered configurations the baseline has no entry for (check mode): reported, not run,
  // not a failure. Pairs of (scenario, configuration).
  std::vector<std::pair<std::string, std::string>> not_in_baseline;
  nlohmann::json baseline;               // the baseline checked against, or as written (update)
};

// The scenario regression. Check mode runs, for each scenario, the configurations its baseline
// entry holds (at the baseline's resolution) and compares; a scenario missing from the baseline
// and a baseline configuration that is not registered are failures. Bad baseline: InputError.
RegressResult Regress(const std::vector<scenario::Scenario>& scenarios, const RegressOptions& options);

}  // namespace skytrack::experiment
