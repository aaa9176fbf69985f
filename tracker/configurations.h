#pragma once
// Tracker configurations: named compositions of parts (parts.h), as data. A configuration is
//   associator (greedy | mht) x kinematic comparator (pixel-ekf | geo-ekf)
//   x optional visual comparator (ssd, ...) x fuser weights (when there is a visual part)
// plus preset option values; every part has typed options (options.h) that a user sets as
// "PART.KEY=VALUE" (skytrack track/run --set). The named configurations (docs/trackers.md):
//   greedy-ekf       greedy, pixel-ekf
//   mht-ekf          mht, pixel-ekf
//   mht-ekf-ssd      mht, pixel-ekf (gates) + ssd, fuser 0.5 / 0.5
//   mht-geoekf-ssd   mht, geo-ekf (gates) + ssd, fuser 0.5 / 0.5; on a sequence without
//                    metadata.csv the geo-ekf part is the pixel EKF, said once on stderr and
//                    reported as Stats()["geo_ekf_fallback_pixel"] = 1.
// The set is open: a learned comparator registers its part (RegisterPart) and a configuration is
// one RegisterConfiguration({"mht-ekf-siamese", "...", "mht", "pixel-ekf", "siamese"}).
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/types.h"
#include "tracker/associator.h"
#include "tracker/options.h"
#include "tracker/parts.h"

namespace skytrack::tracker {

// A configuration as data.
struct TrackerSpec {
  std::string name, description;
  std::string associator;  // part names (parts.h)
  std::string kinematic;
  std::string visual;      // "": kinematic only (no fuser)
  // This configuration's own option values ("PART.KEY", VALUE), applied over the parts' defaults
  // and before the user's settings.
  std::vector<std::pair<std::string, std::string>> presets;
  // The fuser part joining kinematic and visual (only with a visual part): the built-in fixed
  // weights, or a registered fuser part (parts.h, RegisterPart).
  std::string fuser = "fuser";

  // associator, kinematic, then visual and the fuser when there is a visual part, then reacquire.
  std::vector<std::string> Parts() const;
};

// Adds a configuration (throws std::invalid_argument when the name is empty or taken, or a part
// slot is empty; the parts themselves are looked up when it is built).
void RegisterConfiguration(TrackerSpec spec);
// Registered names, in registration order (built-ins first).
std::vector<std::string> ListConfigurations();
// The paper's seven rows, in its table's order: greedy-ekf, mht-ekf-ssd, mht-ekf-siamese,
// mht-ekf-siamese-attn, mht-deepekf-ssd, mht-deepekf-siamese, mht-deepekf-siamese-attn.
const std::vector<std::string>& PaperConfigurations();
// `names` reordered: the paper's rows present in it first, in the paper's order, then the others
// in their given order.
std::vector<std::string> InPaperOrder(const std::vector<std::string>& names);
// Null for an unknown name.
const TrackerSpec* FindConfiguration(const std::string& name);
// One-line description of a configuration ("" for an unknown name).
std::string DescribeConfiguration(const std::string& name);

// The models directory compiled in: the source tree's models/ (weights and model cards of
// learned parts; relative model-file options resolve against it unless --models says otherwise).
std::string DefaultModelsDir();

// What a user adds to a named configuration.
struct TrackerSetup {
  // "PART.KEY" = VALUE, applied in order (a later one wins), each with its source location.
  std::vector<OptionSetting> settings;
  std::string models_dir;  // "": DefaultModelsDir()
  // For runs of several configurations (skytrack run): a setting whose part a configuration
  // does not have is skipped for it (CheckTrackerSetup requires that some configuration has it).
  bool skip_absent_parts = false;
};

// A configuration with every option of every part resolved: the parts' defaults, then the
// configuration's presets, then the setup's settings. Model files are resolved and must exist.
struct ResolvedTracker {
  const TrackerSpec* spec = nullptr;
  std::map<std::string, OptionValues> options;  // by part name
  std::string models_dir;
};

// Bad settings throw InputError at the setting's location, naming option, value and rule:
// unknown part or option, a part the configuration does not have, wrong type, out of range,
// missing model file. An unknown name throws InputError listing the valid names.
ResolvedTracker ResolveTracker(const std::string& name, const TrackerSetup& setup = {});
std::unique_ptr<Associator> BuildTracker(const ResolvedTracker& resolved, const TrackerContext& ctx);
// ResolveTracker + BuildTracker.
std::unique_ptr<Associator> MakeTracker(const std::string& name, const TrackerContext& ctx,
                                        const TrackerSetup& setup = {});
std::unique_ptr<Associator> MakeTracker(const std::string& name, const SequenceInfo& info,
                                        bool has_metadata,
                                        const FrameMetadata* first_metadata = nullptr);
// Checks `setup` against every configuration of `names` before anything runs: each resolves, and
// each setting's part belongs to at least one of them (else InputError).
void CheckTrackerSetup(const std::vector<std::string>& names, const TrackerSetup& setup);

// Markdown tables of every configuration (name, parts, presets, description) and of every part's
// options (key, type, default, range, meaning), generated from the registries: what
// `skytrack trackers` prints and docs/trackers.md holds.
std::string TrackersMarkdown();

}  // namespace skytrack::tracker

// RunTracker and TrackerRun (a configuration run over a sequence, frame by frame) are in
// tracker/run.h, included here for the callers that find them through this header.
#include "tracker/run.h"
