#pragma once
// The parts a tracker configuration is composed of (configurations.h), an open registry:
//   associator   greedy | mht                        (GreedyOptions, MhtOptions)
//   kinematic    pixel-ekf | geo-ekf                  (PixelEkfOptions, GeoEkfOptions; they gate)
//   visual       ssd                                  (SsdOptions; optional, never gates)
//   fuser        the weights of kinematic and visual  (when a configuration has a visual part)
// Each part has a table of typed options (options.h), keyed "PART.KEY" (e.g. "mht.n_scan",
// "pixel-ekf.gate_probability", "fuser.visual_weight"). Learned comparators add themselves with
// RegisterPart (a factory and an options table, model files as kFile options resolved against the
// models directory) and a configuration with RegisterConfiguration: one line each.
// docs/trackers.md lists every part and option.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/types.h"
#include "tracker/associator.h"
#include "tracker/comparator.h"
#include "tracker/geo_ekf.h"
#include "tracker/greedy.h"
#include "tracker/mht/mht.h"
#include "tracker/options.h"
#include "tracker/pixel_ekf.h"
#include "tracker/ssd.h"

namespace skytrack::tracker {

// What a configuration may know about the sequence before the first frame.
struct TrackerContext {
  SequenceInfo info;
  bool has_metadata = false;
  // The first metadata row (anchors the geo EKF's local ENU frame); null without metadata.
  const FrameMetadata* first_metadata = nullptr;
};

// What a comparator part's factory sees besides its options.
struct PartContext {
  const TrackerContext* tracker = nullptr;
  std::string configuration;  // the configuration's name (for messages)
  std::string models_dir;     // where relative model files were resolved
  // Fixed counters the part adds to the tracker's Stats() (e.g. "geoekf_fallback_pixel").
  std::map<std::string, double>* extra_stats = nullptr;
};

enum class PartRole { kAssociator, kKinematic, kVisual, kFuser };
// "associator", "kinematic", "visual", "fuser".
std::string PartRoleName(PartRole role);

using ComparatorPartFactory =
    std::function<std::unique_ptr<SignatureComparator>(const OptionValues&, const PartContext&)>;
using AssociatorPartFactory = std::function<std::unique_ptr<Associator>(
    const OptionValues&, std::unique_ptr<SignatureComparator>)>;

struct PartDefinition {
  std::string name;  // the options' prefix: "mht", "pixel-ekf", ...
  PartRole role = PartRole::kKinematic;
  std::string description;
  std::vector<OptionSpec> options;
  ComparatorPartFactory make_comparator;  // kKinematic, kVisual
  AssociatorPartFactory make_associator;  // kAssociator
};

// Adds a part; throws std::invalid_argument when the name is empty or taken, or the factory of
// its role is missing. The built-in parts are registered first.
void RegisterPart(PartDefinition part);
// Null for an unknown name.
const PartDefinition* FindPart(const std::string& name);
// Every part, in registration order.
std::vector<const PartDefinition*> ListParts();

// The fuser's options.
struct FuserWeights {
  double kinematic_weight = 0.5;
  double visual_weight = 0.5;
};

// The typed options of the built-in parts from resolved values (what their factories build).
GreedyOptions ReadGreedyOptions(const OptionValues& values);
mht::MhtOptions ReadMhtOptions(const OptionValues& values);
PixelEkfOptions ReadPixelEkfOptions(const OptionValues& values);
GeoEkfOptions ReadGeoEkfOptions(const OptionValues& values);
SsdOptions ReadSsdOptions(const OptionValues& values);
FuserWeights ReadFuserWeights(const OptionValues& values);

// The Mahalanobis gate (4-D measurement) of a gate probability p: the chi-square (4 dof)
// quantile, P(chi2_4 <= q) = 1 - exp(-q/2) (1 + q/2) = p, rounded to 4 decimals as in the standard
// tables, so p = 0.99 gives kChi2Dof4P99 = 13.2767 exactly.
double GateChi2FromProbability(double p);

}  // namespace skytrack::tracker
