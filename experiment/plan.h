#pragma once
// A sweep's plan (docs/sweeps.md "plan.json"): how every sample runs, and one entry per sample with
// its parameter values, seed and the resolved scenario it runs, keyed by a hash of what it runs.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/family.h"
#include "tracker/configurations.h"

namespace skytrack::experiment {

inline constexpr const char* kPlanFile = "plan.json";

// How every sample of a sweep runs (recorded in the plan).
struct SampleRunSettings {
  std::vector<std::string> trackers;          // never empty in a plan
  int width_px = 640, height_px = 360;        // the image size of every sample
  std::optional<int> frames;                  // simulate only the first N frames
  // --tracker-file and --set settings, in order, and the models directory ("" the default), as
  // skytrack run takes them (RunOptions::tracker_setup).
  tracker::TrackerSetup tracker_setup;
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

// A parameter value as JSON: the integers of an integer parameter as JSON integers.
nlohmann::json ValueJson(const Parameter& parameter, double value);
// A family parameter as plan.json records it (name, knob, its target, domain).
nlohmann::json ParameterToJson(const Parameter& parameter);
// "a=1, b=2.5": an entry's parameter values for messages ("" without parameters).
std::string ValuesText(const Plan& plan, const PlanEntry& entry);
// {"a": 1, "b": 2.5}: an entry's parameter values as JSON (integers of an integer parameter as
// JSON integers), as result.json and summary.json record them.
nlohmann::json ValuesJson(const Plan& plan, const PlanEntry& entry);

}  // namespace skytrack::experiment
