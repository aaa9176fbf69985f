#pragma once
// Reading, checking and writing scenario files (YAML, docs/scenarios.md).
//
// Every problem with a scenario is a skytrack::InputError whose what() reads
//   FILE:LINE:COL: error: <key path>: <value>: <rule>
// e.g. "scenarios/x.yaml:12:7: error: entities[1].appearance.height_m: 3.5: must be in [1.0, 2.3]".
// Key paths use 0-based list indices, as in the YAML sequence.
#include <string>

#include "scenario/scenario.h"

namespace skytrack::scenario {

// Reads `path`, parses it, fills defaults, resolves it and validates it (ranges, consistency,
// references, assets). Throws InputError on any problem.
Scenario LoadScenario(const std::string& path);

// The same from text. `source_name` appears in messages and gives the default name (its stem);
// `base_dir` is the folder that a relative assets_dir is relative to.
Scenario ParseScenario(const std::string& yaml_text, const std::string& source_name,
                       const std::string& base_dir);

// Checks a Scenario made in code (or after a change) with the same rules the parser applies.
// Errors carry only the file name (no line) and the key path.
void ValidateScenario(const Scenario& scenario);

// The resolved scenario as YAML with every key present. ParseScenario(EmitScenario(s)) == s, and
// emitting that again gives byte-identical text.
std::string EmitScenario(const Scenario& scenario);

// Absolute, normalised path of an asset file `mesh` (relative to assets_dir, or absolute). A
// relative assets_dir is taken relative to the folder of scenario.source_file (the working
// directory when that is empty). The file need not exist.
std::string ResolveAssetPath(const Scenario& scenario, const std::string& mesh);

}  // namespace skytrack::scenario
