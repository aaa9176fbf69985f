#pragma once
// Sweeps over a scenario family (docs/sweeps.md): plan -> samples -> merge, each step through
// files of the sweep folder so that any step can run anywhere (a local worker process today, a
// Slurm array task later) and an interrupted sweep resumes:
//
//   DIR/plan.json              the expanded plan: one entry per sample, its parameter values and
//                              the resolved scenario it runs (written whole, before any sample)
//   DIR/samples/K/run/         the sample's run folder (as `skytrack run` writes it; without the
//                              frame images unless kept)
//   DIR/samples/K/result.json  written whole (temporary file + rename) when sample K ends: its
//                              scores, or its error; a result counts only if its key matches
//                              the plan entry's (the hash of what the sample runs)
//   DIR/samples/K/log.txt      the worker's stdout and stderr
//   DIR/summary.json, DIR/summary.csv, DIR/samples.csv   the merge
//   DIR/search.json            breaking points (--search)
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/family.h"
#include "experiment/search.h"

namespace skytrack::experiment {

inline constexpr const char* kPlanFile = "plan.json";
inline constexpr const char* kResultFile = "result.json";
inline constexpr const char* kSummaryFile = "summary.json";
inline constexpr const char* kSummaryCsvFile = "summary.csv";
inline constexpr const char* kSamplesCsvFile = "samples.csv";
inline constexpr const char* kSearchFile = "search.json";

// How every sample of a sweep runs (recorded in the plan).
struct SampleRunSettings {
  std::vector<std::string> trackers;          // never empty in a plan
  int width_px = 640, height_px = 360;        // the image size of every sample
  std::optional<int> frames;                  // simulate only the first N frames
  std::vector<std::string> tracker_settings;  // "PART.KEY=VALUE" (skytrack run --set)
  std::string models_dir;                     // "" the default
  bool keep_images = false;                   // keep samples/K/run/sequence/img1
};

struct PlanEntry {
  size_t index = 0;
  std::vector<double> values;   // one per Plan::parameters, in order
  uint64_t seed = 0;            // the scenario seed of this sample
  std::string scenario_yaml;    // the resolved scenario the sample runs (EmitScenario)
  std::string key;              // hash of scenario_yaml and the run settings (16 hex digits)
};

struct Plan {
  std::string family, family_file;
  std::string mode;             // "samples", "grid" or "search"
  uint64_t sweep_seed = 0;      // samples: the draws' seed; search: the first scenario seed
  SampleRunSettings run;
  std::vector<Parameter> parameters;  // the family's (search: only the searched one)
  std::vector<PlanEntry> entries;
  nlohmann::json search;        // search: {"parameter", "target", "seeds"}; else null
};

// ---- Plan ----
struct ExpandOptions {
  enum class Mode { kSamples, kGrid };
  Mode mode = Mode::kSamples;
  size_t samples = 0;            // kSamples
  uint64_t seed = 1;             // kSamples: seed of the draws
};

// The run settings of a family's samples: the command line's where given (non-empty trackers,
// set sizes), else the family's `run:`, else every registered configuration at 640x360.
SampleRunSettings ResolveRunSettings(const Family& family, const SampleRunSettings& command_line,
                                     bool width_given, bool height_given);

// Expands the family into a plan: the samples' values (ExpandGrid / DrawSamples), and for each the
// scenario (ApplyParameters, then the run's size and frame overrides) resolved and emitted. A
// sample that makes the scenario invalid throws InputError naming the family file, the sample and
// its values.
Plan ExpandPlan(const Family& family, const SampleRunSettings& run, const ExpandOptions& options);

// One plan entry for these values (nullopt: the base's value), with the scenario seed set when
// `seed` is given. Used by ExpandPlan and the breaking-point search.
PlanEntry MakeEntry(const Family& family, const SampleRunSettings& run,
                    const std::vector<std::optional<double>>& family_values,
                    std::optional<uint64_t> seed, size_t index);

nlohmann::json PlanToJson(const Plan& plan);
// Reads DIR/plan.json strictly (InputError naming the file and the key on anything unexpected).
Plan ReadPlan(const std::string& dir);
void WritePlan(const std::string& dir, const Plan& plan);

// ---- One sample ----
enum class SampleState { kMissing, kOk, kFailed };

// The state of sample `entry` in DIR: kOk / kFailed from a readable result.json whose index and
// key match the entry; kMissing for no file, a file that is not complete JSON of that layout (a
// half-written or corrupt one), or a result of another plan (key mismatch). *result gets the
// parsed file when not missing.
SampleState ReadSampleResult(const std::string& dir, const PlanEntry& entry,
                             nlohmann::json* result = nullptr);

// Runs sample `index` of the plan in DIR (the `skytrack sweep-task` command): simulate, track,
// score into DIR/samples/K/run, then writes DIR/samples/K/result.json. A failure of the sample
// (any exception while it runs) is written as a failed result and returned as false; a bad DIR or
// index throws InputError.
bool RunSampleTask(const std::string& dir, size_t index);

// Records sample `index` of the plan in DIR as failed with `error` (a worker that was stopped:
// `skytrack sweep-task --record-failure`, run by a Slurm task's SIGTERM trap), unless the sample
// already has a valid result (ok or failed), which is kept. Returns true when it wrote one.
bool RecordSampleFailure(const std::string& dir, size_t index, const std::string& error);

// ---- Running samples on worker processes ----
// The command line of the worker that runs sample K (argv; argv[0] the program).
using WorkerCommand = std::function<std::vector<std::string>(size_t index)>;

struct WorkerOptions {
  int jobs = 1;                  // worker processes at once
  bool quiet = false;            // no progress on stderr
  std::string progress_label = "sweep";
};

// Runs the samples `indices` of `plan` (already written to DIR), at most `jobs` at once, each
// as the process `command(K)` with stdout and stderr into DIR/samples/K/log.txt. A worker that
// ends without a valid result (killed, crashed) gets a failed result written for it. Each failed
// sample is reported on stderr ("sweep: sample K (a=1, b=2): failed: ERROR") and the others go
// on. Returns the number of failed samples among `indices`.
size_t RunWorkers(const std::string& dir, const Plan& plan, const std::vector<size_t>& indices,
                  const WorkerCommand& command, const WorkerOptions& options);

// The samples of the plan that have no ok result yet (missing, half-written, failed, stale).
std::vector<size_t> SamplesToRun(const std::string& dir, const Plan& plan);

// ---- Merge ----
// Every numeric field of a configuration's scores, nested keys joined by '.', arrays left out
// ("HOTA", "IDSW", "scorecard.kinds.detection_gap.identity_kept").
std::map<std::string, double> NumericFields(const nlohmann::json& metrics);

// The summary of every result in DIR (docs/sweeps.md "summary.json"): counts, failed samples
// with their errors, missing ones, and per configuration the mean, standard deviation (n - 1),
// min and max of every numeric field over the ok samples, overall and per parameter bin.
nlohmann::json MergeSweep(const std::string& dir, const Plan& plan);
// Writes summary.json, summary.csv and samples.csv into DIR (each whole).
void WriteMerge(const std::string& dir, const Plan& plan, const nlohmann::json& summary);
// The table: a row per configuration (mean ± sd of HOTA, IDF1, MOTA, IDSW, EAO oUID), then per
// parameter a table of `bin_metric`'s mean per bin and configuration.
void PrintSummary(std::ostream& out, const nlohmann::json& summary, const std::string& bin_metric);

// ---- Breaking points ----
struct SearchOptions {
  std::string parameter;         // a parameter name of the family
  Target target;
  int seeds = 3;                 // scenario seeds per probe: first_seed, first_seed + 1, ...
  std::optional<uint64_t> first_seed;  // default: the base scenario's seed
  size_t continuous_points = 65; // a continuous range is searched on this many even values
};

// Finds, per configuration, where over the parameter's values (other parameters at the base's
// values) the target stops being met: each probe runs the value on every seed; it passes when
// the mean of the target metric over the seeds meets the target. Bisection (search.h) per
// configuration, probes shared between configurations. Writes DIR/plan.json (growing each
// round), the samples, and DIR/search.json; returns search.json's document. A target metric that
// the scores do not hold throws InputError naming --target and the fields there are.
nlohmann::json RunSearch(const Family& family, const SampleRunSettings& run,
                         const SearchOptions& options, const std::string& dir,
                         const WorkerCommand& command, const WorkerOptions& workers);
void PrintSearch(std::ostream& out, const nlohmann::json& search);

}  // namespace skytrack::experiment
