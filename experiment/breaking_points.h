#pragma once
// Breaking points of a scenario family (docs/sweeps.md "Breaking points"): per configuration, where
// over one parameter's values the target stops being met, found by bisection (search.h) over
// real samples run on workers; DIR/search.json.
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/family.h"
#include "experiment/plan.h"
#include "experiment/search.h"
#include "experiment/workers.h"

namespace skytrack::experiment {

inline constexpr const char* kSearchFile = "search.json";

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

// The value up to which a configuration of search.json still meets the target (the breaking
// point the README states): the whole range's top for meets_everywhere, last_pass for a
// boundary passing below; none (nullopt) for fails_everywhere, an error, or a boundary passing
// above (a target met only at high values has no "up to").
std::optional<double> HeldUpTo(const nlohmann::json& configuration_result);

// The breaking points of `search` (search.json) against the floors file's
// breaking_points.FAMILY (experiment/regress.h, ReadFloors): one message per configuration
// whose held value is below its floor, or that has a floor and did not run. InputError when
// the floors have no entry for the family or their parameter or target is not the search's.
std::vector<std::string> CheckBreakingPointFloors(const nlohmann::json& search,
                                                  const nlohmann::json& floors,
                                                  const std::string& file);

}  // namespace skytrack::experiment
