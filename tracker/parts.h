#pragma once
// The parts a tracker configuration is composed of (configurations.h), an open registry:
//   associator   greedy | mht                        (GreedyOptions, MhtOptions)
//   kinematic    pixel-ekf | geo-ekf                  (PixelEkfOptions, GeoEkfOptions; they gate)
//   visual       ssd                                  (SsdOptions; optional, never gates)
//   fuser        joins kinematic and visual           (FuserWeights for the built-in "fuser": a
//                                                      fixed weighted sum; registrable, e.g. an
//                                                      adaptive one; when there is a visual part)
//   reacquire    re-acquisition of lost identities    (ReacquireOptions, every configuration; a
//                                                      stage after the associator)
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
#include "tracker/reacquire.h"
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
  // Fixed counters the part adds to the tracker's Stats() (e.g. "geo_ekf_fallback_pixel").
  std::map<std::string, double>* extra_stats = nullptr;
};

enum class PartRole { kAssociator, kKinematic, kVisual, kFuser, kStage };
// "associator", "kinematic", "visual", "fuser", "stage" (built in, after the associator: the
// re-acquisition of lost identities, reacquire_stage.h).
std::string PartRoleName(PartRole role);

using ComparatorPartFactory =
    std::function<std::unique_ptr<SignatureComparator>(const OptionValues&, const PartContext&)>;
using AssociatorPartFactory = std::function<std::unique_ptr<Associator>(
    const OptionValues&, std::unique_ptr<SignatureComparator>)>;
// A fuser part joins a configuration's kinematic and visual comparators into the one comparator
// the associator sees (SignatureComparator; the kinematic one gates, tracker/fuser.h).
using FuserPartFactory = std::function<std::unique_ptr<SignatureComparator>(
    const OptionValues&, std::unique_ptr<SignatureComparator> kinematic,
    std::unique_ptr<SignatureComparator> visual, const PartContext&)>;

// The rules between a part's options that no single option's range can say (mht's
// min_detection_probability <= detection_probability): true when `values` keep them, else false
// with *error "KEYS: VALUES: RULE" (the options struct's IsValid). ResolveTracker checks them, so
// a setting that breaks one is bad input at its place, never a failure when the part is built.
using PartOptionsCheck = std::function<bool(const OptionValues& values, std::string* error)>;

struct PartDefinition {
  std::string name;  // the options' prefix: "mht", "pixel-ekf", ...
  PartRole role = PartRole::kKinematic;
  std::string description;
  std::vector<OptionSpec> options;
  ComparatorPartFactory make_comparator;  // kKinematic, kVisual
  AssociatorPartFactory make_associator;  // kAssociator
  PartOptionsCheck check_options;         // null: the option ranges say everything
  FuserPartFactory make_fuser;            // kFuser
};

// Adds a part; throws std::invalid_argument when the name is empty or taken, or the factory of
// its role is missing (a fuser part needs make_fuser; stages are built in). The built-in parts
// are registered first; "fuser" (the fixed weighted sum) is the built-in fuser.
void RegisterPart(PartDefinition part);
// Null for an unknown name.
const PartDefinition* FindPart(const std::string& name);
// Every part, in registration order.
std::vector<const PartDefinition*> ListParts();

// The fuser's options.
struct FuserWeights {
  double kinematic_weight = 0.5;
  double visual_weight = 0.5;

  // Whether both weights keep their rule in FuserOptionTable() ([0, 1]); otherwise false and
  // *error (when not null) is "KEY: VALUE: RULE".
  bool IsValid(std::string* error) const;
};
// The options of the "fuser" part. The other built-in parts' tables live beside their options
// structs: GreedyOptionTable (greedy.h), mht::MhtOptionTable (mht/mht.h), PixelEkfOptionTable
// (pixel_ekf.h), GeoEkfOptionTable (geo_ekf.h), SsdOptionTable (ssd.h).
const OptionTable<FuserWeights>& FuserOptionTable();

// The typed options of the built-in parts from resolved values (what their factories build).
GreedyOptions ReadGreedyOptions(const OptionValues& values);
mht::MhtOptions ReadMhtOptions(const OptionValues& values);
PixelEkfOptions ReadPixelEkfOptions(const OptionValues& values);
GeoEkfOptions ReadGeoEkfOptions(const OptionValues& values);
SsdOptions ReadSsdOptions(const OptionValues& values);
FuserWeights ReadFuserWeights(const OptionValues& values);
ReacquireOptions ReadReacquireOptions(const OptionValues& values);

// GateChi2FromProbability, the gate of the EKFs' gate_probability option: tracker/pixel_ekf.h.

}  // namespace skytrack::tracker
