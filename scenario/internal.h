#pragma once
// Private to scenario/: the pieces ParseScenario chains together.
#include <map>
#include <string>
#include <utility>

#include "scenario/scenario.h"

namespace skytrack::scenario::internal {

// Key path ("entities[1].appearance.height_m") -> 1-based {line, column} of its YAML value.
using MarkMap = std::map<std::string, std::pair<int, int>>;

// Fills what the file left to be worked out: the name (stem of source_name), each entity's speed
// and mesh by kind, each occluder's mesh by kind, and assets_dir as an absolute, normalised path
// (relative ones are taken from base_dir).
void Resolve(Scenario* scenario, const std::string& source_name, const std::string& base_dir);

// Every range in schema.h, then the consistency, reference and asset rules. Errors point at the
// value's place in `marks` (or the nearest enclosing key that has one).
void Validate(const Scenario& scenario, const std::string& file, const MarkMap& marks);

}  // namespace skytrack::scenario::internal
