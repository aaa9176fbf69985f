#pragma once
// Private to scenario/: the pieces ParseScenario chains together.
#include <array>
#include <map>
#include <optional>
#include <type_traits>
#include <vector>
#include <string>
#include <utility>

#include "scenario/scenario.h"
#include "scenario/schema.h"

namespace skytrack::scenario::internal {

// Type traits the schema walkers (reader, validator, emitter) dispatch on.
template <class T>
struct IsStdArray : std::false_type {};
template <size_t N>
struct IsStdArray<std::array<double, N>> : std::true_type {};
template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

// Key path ("entities[1].appearance.height_m") -> 1-based {line, column} of its YAML value.
using MarkMap = std::map<std::string, std::pair<int, int>>;

// Fills what the file left to be worked out: the name (stem of source_name), each entity's speed
// and mesh by kind, each occluder's mesh by kind, the pan_deg / tilt_deg of each angle keyframe
// (one without aim_m: kKeyframePanDeg, kKeyframeTiltDeg), and assets_dir as an absolute, normalised path
// (relative ones are taken from base_dir). When the file did not give assets_dir and the default
// "../scenes" is not a folder there, the project's own scenes folder (ProjectScenesDir) is used.
void Resolve(Scenario* scenario, const std::string& source_name, const std::string& base_dir,
             bool assets_dir_given);

// The project's scenes folder, the first that is a folder of: $SKYTRACK_SCENES_DIR, the source
// tree's scenes/ (SKYTRACK_SOURCE_SCENES_DIR, compiled in), the installed
// share/skytrack/scenes (SKYTRACK_INSTALLED_SCENES_DIR). nullopt when none is.
std::optional<std::string> ProjectScenesDir();

// Every range in schema.h, then the consistency, reference and asset rules. Errors point at the
// value's place in `marks` (or the nearest enclosing key that has one).
void Validate(const Scenario& scenario, const std::string& file, const MarkMap& marks);

// A range rule as messages show it: "must be in [0.0, 1.0]", "must be >= 0" (integer bounds
// without a decimal point), and whether x satisfies it (validate.cc; also scenario/paths.cc).
std::string RangeText(const schema::Rule& rule, bool integer);
bool InRange(double x, const schema::Rule& rule);

}  // namespace skytrack::scenario::internal
