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

// The scenario regression (baselines, floors, seeds): experiment/regress.h.

}  // namespace skytrack::experiment
