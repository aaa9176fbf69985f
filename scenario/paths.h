#pragma once
// Numeric fields of a scenario named by their key path, as messages and docs/scenarios.md write
// them: "seed", "detector.clutter_per_frame", "events[0].last_frame",
// "occluders[1].position_m[0]", "entities[2].waypoints[0].t_s". This is what a scenario family
// varies (experiment/family.h, docs/sweeps.md). The paths, the kinds of number and the per-value
// ranges are those of the scenario schema itself (scenario/schema.h), so a path that the strict
// reader would refuse is refused here too.
#include <optional>
#include <string>

#include "scenario/scenario.h"

namespace skytrack::scenario {

enum class NumberKind {
  kReal,      // double
  kInteger,   // int (frames, pixels)
  kUnsigned,  // uint64_t (seed)
};

// What a path names: the kind of number and its own range ("" rule text: any finite number).
struct NumericFieldInfo {
  std::string path;
  NumberKind kind = NumberKind::kReal;
  bool optional = false;   // an optional key (e.g. waypoints[k].t_s); setting it gives it a value
  bool has_range = false;
  double lo = 0, hi = 0;
  bool lo_open = false, hi_open = false;
};

// Looks `path` up in `scenario` (list indices must exist in it). nullopt when the path does not
// name a number of this scenario; *why then says what is wrong in words for a message, e.g.
// "detector has no key clutter_rate (its keys: pd_max, area_half_px2, ...)",
// "events has 1 item; there is no events[3]", "is not a number (true or false)".
std::optional<NumericFieldInfo> FindNumericField(const Scenario& scenario, const std::string& path,
                                                 std::string* why);

// "" when `value` is allowed for the field by itself (an integer for integer kinds, >= 0 for
// unsigned, finite, within the field's range), else the rule broken ("must be in [0.0, 1.0]",
// "must be an integer"). Rules between fields (e.g. last_frame >= first_frame) are
// ValidateScenario's.
std::string CheckNumericValue(const NumericFieldInfo& field, double value);

// Sets the field (integers from a value CheckNumericValue accepts). Throws std::invalid_argument
// when `path` does not name a number of `scenario` (FindNumericField first).
void SetNumericField(Scenario* scenario, const std::string& path, double value);

// The field's value; nullopt when the path names no number or names an optional key without a
// value.
std::optional<double> GetNumericField(const Scenario& scenario, const std::string& path);

}  // namespace skytrack::scenario
