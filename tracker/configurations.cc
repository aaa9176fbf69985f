#include "tracker/configurations.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>

#include "core/error.h"
#include "tracker/counters.h"
#include "tracker/fuser.h"
#include "tracker/reacquire_stage.h"

#ifndef SKYTRACK_MODELS_DIR
#define SKYTRACK_MODELS_DIR "models"
#endif

namespace skytrack::tracker {
namespace {

// Adds fixed entries (e.g. a documented fallback) to an associator's Stats.
class WithExtraStats final : public Associator {
 public:
  WithExtraStats(std::unique_ptr<Associator> inner, std::map<std::string, double> extra)
      : inner_(std::move(inner)), extra_(std::move(extra)) {}
  std::string name() const override { return inner_->name(); }
  void ProcessFrame(const FrameInput& frame) override { inner_->ProcessFrame(frame); }
  std::vector<TrackBox> Finish() override { return inner_->Finish(); }
  std::vector<TrackBox> ConfirmedTracks() const override { return inner_->ConfirmedTracks(); }
  std::map<std::string, double> Stats() const override {
    auto s = inner_->Stats();
    MergeCounters(extra_, &s);
    return s;
  }

 private:
  std::unique_ptr<Associator> inner_;
  std::map<std::string, double> extra_;
};

// The named configurations (docs/trackers.md), in the order they are listed.
std::deque<TrackerSpec>& Registry() {
  static std::deque<TrackerSpec> registry = {
      {"greedy-ekf", "greedy association, pixel EKF (the paper's baseline)", "greedy", "pixel-ekf", "", {}},
      {"mht-ekf", "track-oriented MHT, pixel EKF only", "mht", "pixel-ekf", "", {}},
      {"mht-ekf-ssd", "track-oriented MHT, 50/50 fusion of pixel EKF and chip SSD", "mht",
       "pixel-ekf", "ssd", {}},
      {"mht-geoekf-ssd",
       "track-oriented MHT, 50/50 fusion of ground-plane EKF (through the metadata camera) and "
       "chip SSD; pixel EKF without metadata",
       "mht", "geo-ekf", "ssd", {}},
      {"mht-geoekf-ssd-adaptive",
       "as mht-geoekf-ssd, the two scores weighed per pair by the adaptive fuser fitted for it "
       "(models/fuser-mht-geoekf-ssd.json)",
       "mht", "geo-ekf", "ssd", {{"adaptive-fuser.weights", "fuser-mht-geoekf-ssd.json"}},
       "adaptive-fuser"},
  };
  return registry;
}

std::string Join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::vector<std::string> PartNames() {
  std::vector<std::string> names;
  for (const PartDefinition* p : ListParts()) names.push_back(p->name);
  return names;
}

const PartDefinition& PartOf(const TrackerSpec& spec, const std::string& name) {
  const PartDefinition* p = FindPart(name);
  if (!p) throw std::invalid_argument("configuration " + spec.name + ": unknown part " + name);
  return *p;
}

const OptionSpec* FindOption(const PartDefinition& part, const std::string& key) {
  for (const OptionSpec& o : part.options)
    if (o.key == key) return &o;
  return nullptr;
}

// Applies one "PART.KEY" = text to `resolved`. Returns false when skipped (the configuration
// lacks the part and absent parts may be skipped).
bool Apply(const TrackerSpec& spec, const std::vector<std::string>& parts, const OptionSetting& s,
           bool skip_absent_parts, ResolvedTracker* resolved) {
  const size_t dot = s.key.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == s.key.size())
    throw InputError(s.where, s.key, s.value, "an option is PART.KEY (e.g. mht.n_scan)");
  const std::string part_name = s.key.substr(0, dot), key = s.key.substr(dot + 1);
  const PartDefinition* part = FindPart(part_name);
  if (!part)
    throw InputError(s.where, s.key, s.value, "unknown part " + part_name + "; parts: " + Join(PartNames()));
  if (std::find(parts.begin(), parts.end(), part_name) == parts.end()) {
    if (skip_absent_parts) return false;
    throw InputError(s.where, s.key, s.value,
                     "configuration " + spec.name + " has no part " + part_name + "; its parts: " + Join(parts));
  }
  const OptionSpec* option = FindOption(*part, key);
  if (!option) {
    std::vector<std::string> keys;
    for (const OptionSpec& o : part->options) keys.push_back(o.key);
    throw InputError(s.where, s.key, s.value,
                     "unknown option of " + part_name + "; its options: " + Join(keys));
  }
  resolved->options[part_name].Set(
      key, ParseOptionValue(*option, s.key, s.value, s.where, resolved->models_dir));
  return true;
}

}  // namespace

std::vector<std::string> TrackerSpec::Parts() const {
  std::vector<std::string> p{associator, kinematic};
  if (!visual.empty()) {
    p.push_back(visual);
    p.push_back(fuser);
  }
  p.push_back("reacquire");
  return p;
}

void RegisterConfiguration(TrackerSpec spec) {
  if (spec.name.empty()) throw std::invalid_argument("RegisterConfiguration: empty name");
  if (FindConfiguration(spec.name))
    throw std::invalid_argument("RegisterConfiguration: " + spec.name + " exists");
  if (spec.associator.empty() || spec.kinematic.empty())
    throw std::invalid_argument("RegisterConfiguration: " + spec.name +
                                ": needs an associator and a kinematic part");
  if (!spec.visual.empty() && spec.fuser.empty())
    throw std::invalid_argument("RegisterConfiguration: " + spec.name +
                                ": a visual part needs a fuser part");
  Registry().push_back(std::move(spec));
}

std::vector<std::string> ListConfigurations() {
  std::vector<std::string> names;
  for (const TrackerSpec& s : Registry()) names.push_back(s.name);
  return names;
}

const std::vector<std::string>& PaperConfigurations() {
  static const std::vector<std::string> rows = {
      "greedy-ekf",      "mht-ekf-ssd",         "mht-ekf-siamese",         "mht-ekf-siamese-attn",
      "mht-deepekf-ssd", "mht-deepekf-siamese", "mht-deepekf-siamese-attn"};
  return rows;
}

std::vector<std::string> InPaperOrder(const std::vector<std::string>& names) {
  std::vector<std::string> out;
  const auto& paper = PaperConfigurations();
  for (const std::string& p : paper)
    if (std::find(names.begin(), names.end(), p) != names.end()) out.push_back(p);
  for (const std::string& n : names)
    if (std::find(paper.begin(), paper.end(), n) == paper.end()) out.push_back(n);
  return out;
}

const TrackerSpec* FindConfiguration(const std::string& name) {
  for (const TrackerSpec& s : Registry())
    if (s.name == name) return &s;
  return nullptr;
}

std::string DescribeConfiguration(const std::string& name) {
  const TrackerSpec* s = FindConfiguration(name);
  return s ? s->description : "";
}

std::string DefaultModelsDir() { return SKYTRACK_MODELS_DIR; }

ResolvedTracker ResolveTracker(const std::string& name, const TrackerSetup& setup) {
  const TrackerSpec* spec = FindConfiguration(name);
  if (!spec) {
    throw InputError({"", 0, 0}, "--tracker", name,
                     "unknown tracker configuration; valid names: " + Join(ListConfigurations()));
  }
  ResolvedTracker r;
  r.spec = spec;
  r.models_dir = setup.models_dir.empty() ? DefaultModelsDir() : setup.models_dir;
  const std::vector<std::string> parts = spec->Parts();
  // Defaults (model files are resolved last, when no setting replaced them).
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string& p = parts[i];
    const PartDefinition& part = PartOf(*spec, p);
    const PartRole slot_role = p == spec->associator ? PartRole::kAssociator
                               : p == spec->kinematic ? PartRole::kKinematic
                               : p == spec->visual    ? PartRole::kVisual
                               : p == spec->fuser     ? PartRole::kFuser
                                                      : PartRole::kStage;
    if (part.role != slot_role)
      throw std::invalid_argument("configuration " + spec->name + ": part " + p + " is a " +
                                  PartRoleName(part.role) + " part, not a " +
                                  PartRoleName(slot_role) + " one");
    OptionValues& values = r.options[p];
    for (const OptionSpec& o : part.options) values.Set(o.key, o.default_value);
  }
  std::map<std::string, bool> file_set;
  // Where each part's options were last set, for the rules between them.
  std::map<std::string, SourceLocation> last_set;
  const SourceLocation preset_where{"configuration " + spec->name, 0, 0};
  for (const auto& [key, value] : spec->presets) {
    if (Apply(*spec, parts, {key, value, preset_where}, false, &r)) {
      file_set[key] = true;
      last_set[key.substr(0, key.find('.'))] = preset_where;
    }
  }
  for (const OptionSetting& s : setup.settings) {
    if (Apply(*spec, parts, s, setup.skip_absent_parts, &r)) {
      file_set[s.key] = true;
      last_set[s.key.substr(0, s.key.find('.'))] = s.where;
    }
  }
  for (const std::string& p : parts) {
    const PartDefinition& part = PartOf(*spec, p);
    std::string error;
    if (part.check_options && !part.check_options(r.options[p], &error)) {
      const auto at = last_set.find(p);
      throw InputError(at == last_set.end() ? preset_where : at->second, "", "", p + "." + error);
    }
  }
  for (const std::string& p : parts) {
    for (const OptionSpec& o : PartOf(*spec, p).options) {
      const std::string full = p + "." + o.key;
      if (o.type != OptionType::kFile || file_set.count(full)) continue;
      const std::string& text = std::get<std::string>(o.default_value);
      if (text.empty()) continue;  // not set: the part decides whether it needs one
      r.options[p].Set(o.key, ParseOptionValue(o, full, text, {"", 0, 0}, r.models_dir));
    }
  }
  return r;
}

std::unique_ptr<Associator> BuildTracker(const ResolvedTracker& r, const TrackerContext& ctx) {
  const TrackerSpec& spec = *r.spec;
  std::map<std::string, double> extra;
  PartContext pc;
  pc.tracker = &ctx;
  pc.configuration = spec.name;
  pc.models_dir = r.models_dir;
  pc.extra_stats = &extra;
  std::unique_ptr<SignatureComparator> scorer =
      PartOf(spec, spec.kinematic).make_comparator(r.options.at(spec.kinematic), pc);
  if (!spec.visual.empty()) {
    auto visual = PartOf(spec, spec.visual).make_comparator(r.options.at(spec.visual), pc);
    scorer = PartOf(spec, spec.fuser)
                 .make_fuser(r.options.at(spec.fuser), std::move(scorer), std::move(visual), pc);
  }
  const ReacquireAppearance* appearance = scorer->reacquire_appearance();
  auto associator =
      PartOf(spec, spec.associator).make_associator(r.options.at(spec.associator), std::move(scorer));
  const ReacquireOptions reacquire = ReadReacquireOptions(r.options.at("reacquire"));
  if (reacquire.enabled) {
    ReacquireStageSetup stage;
    stage.options = reacquire;
    stage.calibration = ReadReacquireCalibration(
        reacquire.calibration.empty() ? DefaultModelsDir() + "/reacquire-calibration.json"
                                      : reacquire.calibration);
    stage.appearance = appearance;
    const FrameMetadata* md0 = ctx.has_metadata ? ctx.first_metadata : nullptr;
    if (md0 && std::isfinite(md0->frame_center_latitude_deg) &&
        std::isfinite(md0->frame_center_longitude_deg) && std::isfinite(md0->frame_center_elevation_m))
      stage.anchor = geometry::Geodetic{md0->frame_center_latitude_deg, md0->frame_center_longitude_deg,
                                        md0->frame_center_elevation_m};
    associator = MakeReacquiringAssociator(std::move(associator), std::move(stage));
  }
  if (extra.empty()) return associator;
  return std::make_unique<WithExtraStats>(std::move(associator), std::move(extra));
}

std::unique_ptr<Associator> MakeTracker(const std::string& name, const TrackerContext& ctx,
                                        const TrackerSetup& setup) {
  return BuildTracker(ResolveTracker(name, setup), ctx);
}

std::unique_ptr<Associator> MakeTracker(const std::string& name, const SequenceInfo& info,
                                        bool has_metadata, const FrameMetadata* first_metadata) {
  TrackerContext ctx;
  ctx.info = info;
  ctx.has_metadata = has_metadata;
  ctx.first_metadata = has_metadata ? first_metadata : nullptr;
  return MakeTracker(name, ctx);
}

void CheckTrackerSetup(const std::vector<std::string>& names, const TrackerSetup& setup) {
  std::vector<std::string> parts;
  for (const std::string& n : names) {
    ResolveTracker(n, setup);
    for (const std::string& p : FindConfiguration(n)->Parts())
      if (std::find(parts.begin(), parts.end(), p) == parts.end()) parts.push_back(p);
  }
  for (const OptionSetting& s : setup.settings) {
    const std::string part = s.key.substr(0, s.key.find('.'));
    if (std::find(parts.begin(), parts.end(), part) == parts.end())
      throw InputError(s.where, s.key, s.value,
                       "no configuration of this run has part " + part + "; their parts: " + Join(parts));
  }
}

std::string TrackersMarkdown() {
  std::string md = "| configuration | associator | kinematic | visual | fuser | presets | what |\n|---|---|---|---|---|---|---|\n";
  for (const TrackerSpec& s : Registry()) {
    std::string presets;
    for (const auto& [k, v] : s.presets) presets += (presets.empty() ? "" : ", ") + k + "=" + v;
    md += "| `" + s.name + "` | " + s.associator + " | " + s.kinematic + " | " +
          (s.visual.empty() ? "-" : s.visual) + " | " + (s.visual.empty() ? "-" : s.fuser) + " | " +
          (presets.empty() ? "-" : presets) + " | " +
          s.description + " |\n";
  }
  for (const PartDefinition* p : ListParts()) {
    md += "\n### " + p->name + " (" + PartRoleName(p->role) + ")\n\n" + p->description + "\n\n";
    md += "| option | type | default | range | meaning |\n|---|---|---|---|---|\n";
    for (const OptionSpec& o : p->options) {
      const bool numeric = o.type == OptionType::kInt || o.type == OptionType::kReal;
      const std::string def = FormatOptionValue(o.default_value);
      md += "| `" + p->name + "." + o.key + "` | " + OptionTypeName(o.type) + " | " +
            (def.empty() ? "-" : def) + " | " +
            (numeric ? o.range.Text() : o.type == OptionType::kBool ? "true, false" : "-") +
            " | " + o.doc + " |\n";
    }
  }
  return md;
}

}  // namespace skytrack::tracker
