#pragma once
// Scenario families: a base scenario and the parameters a sweep varies (docs/sweeps.md).
//
//   family: walker_gap                    # optional; default: the file name without extension
//   base: bases/walker_gap.yaml           # required; a scenario file, relative to this file
//   run: {width_px: 640, height_px: 360, frames: 80, trackers: [greedy-ekf, mht-ekf]}
//   vary:
//     - {knob: gap_length_frames, event: 0, range: {min: 1, max: 40, step: 1}}
//     - {path: detector.clutter_per_frame, choices: [0, 0.5, 2]}
//     - {path: occluders[0].position_m[0], name: building_east_m, range: {min: -20, max: 20}}
//
// A parameter is a raw key path of the scenario (scenario/paths.h: any number the scenario file
// holds) or a named knob, a derived parameter that sets several fields (Knob below). Its values
// are a range {min, max, step?} or a list of choices. Reading is strict, as for scenarios: an
// unknown key, a bad path, a non-number, min > max, a step <= 0, a value outside the field's own
// range, or a value that makes the base scenario invalid is an InputError
// "FILE:LINE:COL: error: vary[0].range.max: 60: <rule>" (exit 2).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "scenario/scenario.h"

namespace skytrack::experiment {

// Derived parameters: what a raw path cannot say.
enum class Knob {
  kPath,                   // a raw key path (`path:`)
  kGapLengthFrames,        // events[event].last_frame = first_frame + L - 1 (a detection_gap)
  kCrossingAngleDeg,       // entities [a, b]: b's path turned about the crossing point so that
                           // b's first leg points angle degrees counter-clockwise of a's
  kColourDistance,         // entities [a, b]: b's `part` colour = a's + d * (unit direction
                           // from a's to b's in the base): linear-RGB Euclidean distance d
  kZoomRatio,              // camera.zoom[keyframe].hfov_deg = zoom[keyframe - 1].hfov_deg / r
  kFrameRateSameDuration,  // frame_rate_hz, with frame_count and every event's frames rescaled
                           // so that the run lasts as long and events keep their times
};

// YAML name <-> knob ("gap_length_frames", ...); kPath has none.
const char* KnobName(Knob knob);
std::optional<Knob> KnobFromName(const std::string& name);

// The values a parameter takes.
struct Domain {
  bool integer = false;               // every value is an integer (integer field or knob)
  // A range: [min, max], stepped (min + k step, k = 0, 1, ... while <= max) or continuous.
  bool is_range = true;
  double min = 0, max = 0;
  std::optional<double> step;
  std::vector<double> choices;        // when !is_range, in the file's order

  // Finite: choices, or a range with a step (or an integer range: step 1).
  bool Finite() const;
  // The finite set in order (choices as listed; a range ascending): Count() values, the k-th
  // At(k). Only when Finite().
  size_t Count() const;
  double At(size_t k) const;
  std::vector<double> Values() const;
};

struct Parameter {
  std::string name;                   // unique in the family; default: the path or knob name
  Knob knob = Knob::kPath;
  std::string path;                   // kPath
  int event = 0;                      // kGapLengthFrames
  std::vector<std::string> entities;  // kCrossingAngleDeg, kColourDistance: [a, b]
  std::string part;                   // kColourDistance: shirt, trousers, skin, hat_colour, body
  int keyframe = 0;                   // kZoomRatio (>= 1)
  std::optional<scenario::Vec2> pivot_m;  // kCrossingAngleDeg: the point b turns about
  Domain domain;
  SourceLocation where;               // the parameter's place in the family file
};

// How each sample runs, from the family's `run:` map (command-line options replace them).
struct RunDefaults {
  std::optional<int> width_px, height_px, frames;
  std::vector<std::string> trackers;  // empty: not said
};

struct Family {
  std::string name;                   // `family:` or the file's stem
  std::string source_file;
  std::string base_file;              // as resolved (relative to the family file's folder)
  scenario::Scenario base;            // loaded and validated
  RunDefaults run;
  std::vector<Parameter> parameters;  // in the file's order
};

// Reads and checks a family file (and its base scenario). Throws InputError on any problem.
Family LoadFamily(const std::string& path);
// The same from text; `base_dir` is the folder `base:` is relative to.
Family ParseFamily(const std::string& yaml_text, const std::string& source_name,
                   const std::string& base_dir);

// The index of the parameter called `name`, or -1.
int FindParameter(const Family& family, const std::string& name);

// The base scenario with parameter i set to values[i] for each i where values[i] has a value,
// validated. A combination that makes the scenario invalid throws InputError naming the family
// file, the parameters' values and the scenario's rule.
scenario::Scenario ApplyParameters(const Family& family,
                                   const std::vector<std::optional<double>>& values);

// The product of every parameter's finite set, the last parameter varying fastest. Throws
// InputError naming the parameter when one is not finite (a continuous range) and when the grid
// would hold more than max_samples.
std::vector<std::vector<double>> ExpandGrid(const Family& family, size_t max_samples = 100000);

// `count` samples drawn from a generator seeded with `seed` (std::mt19937_64, portable uniforms):
// per sample, per parameter in order, one uniform draw u in [0, 1): choice floor(u n), stepped
// value min + floor(u n) step (n values), continuous min + u (max - min). Deterministic.
std::vector<std::vector<double>> DrawSamples(const Family& family, size_t count, uint64_t seed);

// A parameter value as plan.json and the tables show it: integers plainly, others in the
// shortest form that reads back to the same double.
std::string FormatValue(double value);

}  // namespace skytrack::experiment
