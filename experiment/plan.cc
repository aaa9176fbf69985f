// The sweep plan: expansion of a family into samples, plan.json written and read strictly.
#include "experiment/plan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "experiment/experiment.h"
#include "scenario/load.h"
#include "sim/pipeline/simulator.h"
#include "tracker/configurations.h"
#include "tracker/options.h"

namespace skytrack::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kPlanVersion = 2;  // 2: run.tracker_setup (was tracker_settings, models_dir)

// FNV-1a, 64 bits: the key that ties a result to the exact sample it ran.
std::string Hash(const std::string& text) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string EntryKey(const std::string& scenario_yaml, const SampleRunSettings& run) {
  std::string text = scenario_yaml + "\ntrackers:";
  for (const auto& t : run.trackers) text += " " + t;
  text += "\nsettings:";
  for (const auto& s : run.tracker_setup.settings) text += " " + s.key + "=" + s.value;
  text += "\nmodels_dir: " + run.tracker_setup.models_dir + "\n";
  return Hash(text);
}

// Strict reading of the machine-written plan: every problem names the file and the key path.
class PlanReader final {
 public:
  explicit PlanReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& rule) const {
    throw InputError(SourceLocation{file_, 0, 0}, path, "", rule);
  }
  const json& At(const json& j, const std::string& key, const std::string& path) const {
    if (!j.is_object() || !j.contains(key)) Fail(path.empty() ? key : path + "." + key, "missing");
    return j.at(key);
  }
  std::string String(const json& j, const std::string& key, const std::string& path) const {
    const json& v = At(j, key, path);
    if (!v.is_string()) Fail(Join(path, key), "must be a string");
    return v.get<std::string>();
  }
  double Number(const json& j, const std::string& key, const std::string& path) const {
    const json& v = At(j, key, path);
    if (!v.is_number()) Fail(Join(path, key), "must be a number");
    return v.get<double>();
  }
  uint64_t Unsigned(const json& j, const std::string& key, const std::string& path) const {
    const json& v = At(j, key, path);
    if (!v.is_number_unsigned()) Fail(Join(path, key), "must be a non-negative integer");
    return v.get<uint64_t>();
  }
  bool Bool(const json& j, const std::string& key, const std::string& path) const {
    const json& v = At(j, key, path);
    if (!v.is_boolean()) Fail(Join(path, key), "must be true or false");
    return v.get<bool>();
  }
  std::vector<std::string> Strings(const json& j, const std::string& key, const std::string& path) const {
    const json& v = At(j, key, path);
    if (!v.is_array()) Fail(Join(path, key), "must be a list of strings");
    std::vector<std::string> out;
    for (const auto& s : v) {
      if (!s.is_string()) Fail(Join(path, key), "must be a list of strings");
      out.push_back(s.get<std::string>());
    }
    return out;
  }
  // TrackerSetupToJson's layout (experiment.h).
  tracker::TrackerSetup TrackerSetup(const json& j, const std::string& path) const {
    tracker::TrackerSetup setup;
    const json& settings = At(j, "settings", path);
    if (!settings.is_array()) Fail(Join(path, "settings"), "must be a list");
    for (size_t i = 0; i < settings.size(); ++i) {
      const std::string at = path + ".settings[" + std::to_string(i) + "]";
      tracker::OptionSetting s;
      s.key = String(settings[i], "key", at);
      s.value = String(settings[i], "value", at);
      s.where.file = String(settings[i], "file", at);
      s.where.line = static_cast<int>(Unsigned(settings[i], "line", at));
      s.where.column = static_cast<int>(Unsigned(settings[i], "column", at));
      setup.settings.push_back(std::move(s));
    }
    setup.models_dir = String(j, "models_dir", path);
    return setup;
  }
  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  Plan Read(const json& j) const {
    if (!j.is_object()) Fail("(top level)", "must be a JSON object");
    if (String(j, "format", "") != "skytrack-sweep-plan") Fail("format", "must be skytrack-sweep-plan");
    if (Number(j, "version", "") != kPlanVersion)
      Fail("version", "must be " + std::to_string(kPlanVersion) + " (written by another skytrack?)");
    Plan p;
    p.family = String(j, "family", "");
    p.family_file = String(j, "family_file", "");
    p.mode = String(j, "mode", "");
    if (p.mode != "samples" && p.mode != "grid" && p.mode != "search")
      Fail("mode", "must be samples, grid or search");
    p.sweep_seed = Unsigned(j, "seed", "");
    const json& run = At(j, "run", "");
    p.run.trackers = Strings(run, "trackers", "run");
    if (p.run.trackers.empty()) Fail("run.trackers", "must name at least 1 configuration");
    p.run.width_px = static_cast<int>(Number(run, "width_px", "run"));
    p.run.height_px = static_cast<int>(Number(run, "height_px", "run"));
    const json& frames = At(run, "frames", "run");
    if (!frames.is_null()) p.run.frames = static_cast<int>(Number(run, "frames", "run"));
    p.run.tracker_setup = TrackerSetup(At(run, "tracker_setup", "run"), "run.tracker_setup");
    p.run.keep_images = Bool(run, "keep_images", "run");
    const json& params = At(j, "parameters", "");
    if (!params.is_array()) Fail("parameters", "must be a list");
    for (size_t i = 0; i < params.size(); ++i) {
      const std::string path = "parameters[" + std::to_string(i) + "]";
      const json& q = params[i];
      Parameter par;
      par.name = String(q, "name", path);
      const std::string knob = String(q, "knob", path);
      if (knob != "path") {
        const auto k = KnobFromName(knob);
        if (!k) Fail(path + ".knob", "unknown knob " + knob);
        par.knob = *k;
      } else {
        par.path = String(q, "path", path);
      }
      par.domain.integer = Bool(q, "integer", path);
      if (q.contains("range")) {
        const json& r = q["range"];
        par.domain.is_range = true;
        par.domain.min = Number(r, "min", path + ".range");
        par.domain.max = Number(r, "max", path + ".range");
        if (r.contains("step")) par.domain.step = Number(r, "step", path + ".range");
      } else {
        const json& c = At(q, "choices", path);
        if (!c.is_array() || c.empty()) Fail(path + ".choices", "must be a list of numbers");
        par.domain.is_range = false;
        for (const auto& v : c) {
          if (!v.is_number()) Fail(path + ".choices", "must be a list of numbers");
          par.domain.choices.push_back(v.get<double>());
        }
      }
      p.parameters.push_back(std::move(par));
    }
    p.search = j.contains("search") ? j["search"] : json();
    const json& samples = At(j, "samples", "");
    if (!samples.is_array()) Fail("samples", "must be a list");
    for (size_t i = 0; i < samples.size(); ++i) {
      const std::string path = "samples[" + std::to_string(i) + "]";
      const json& s = samples[i];
      PlanEntry e;
      e.index = static_cast<size_t>(Unsigned(s, "index", path));
      if (e.index != i) Fail(path + ".index", "must be " + std::to_string(i) + " (samples in order)");
      const json& values = At(s, "parameters", path);
      for (const Parameter& par : p.parameters) {
        const double v = Number(values, par.name, path + ".parameters");
        e.values.push_back(v);
      }
      e.seed = Unsigned(s, "seed", path);
      e.key = String(s, "key", path);
      e.scenario_yaml = String(s, "scenario", path);
      p.entries.push_back(std::move(e));
    }
    return p;
  }

 private:
  std::string file_;
};

}  // namespace

// A value as JSON: integers of an integer parameter as JSON integers.
json ValueJson(const Parameter& p, double v) {
  if (p.domain.integer && std::fabs(v) < 9007199254740992.0) return json(static_cast<int64_t>(v));
  return json(v);
}

json ParameterToJson(const Parameter& p) {
  json j;
  j["name"] = p.name;
  j["knob"] = p.knob == Knob::kPath ? "path" : KnobName(p.knob);
  if (p.knob == Knob::kPath) j["path"] = p.path;
  if (p.knob == Knob::kGapLengthFrames) j["event"] = p.event;
  if (!p.entities.empty()) j["entities"] = p.entities;
  if (!p.part.empty()) j["part"] = p.part;
  if (p.knob == Knob::kZoomRatio) j["keyframe"] = p.keyframe;
  if (p.pivot_m) j["pivot_m"] = *p.pivot_m;
  j["integer"] = p.domain.integer;
  if (p.domain.is_range) {
    json r = {{"min", ValueJson(p, p.domain.min)}, {"max", ValueJson(p, p.domain.max)}};
    if (p.domain.step) r["step"] = ValueJson(p, *p.domain.step);
    j["range"] = r;
  } else {
    json c = json::array();
    for (double v : p.domain.choices) c.push_back(ValueJson(p, v));
    j["choices"] = c;
  }
  return j;
}

std::string ValuesText(const Plan& plan, const PlanEntry& e) {
  std::string out;
  for (size_t i = 0; i < plan.parameters.size() && i < e.values.size(); ++i)
    out += (out.empty() ? "" : ", ") + plan.parameters[i].name + "=" + FormatValue(e.values[i]);
  return out;
}

json ValuesJson(const Plan& plan, const PlanEntry& e) {
  json j = json::object();
  for (size_t i = 0; i < plan.parameters.size() && i < e.values.size(); ++i)
    j[plan.parameters[i].name] = ValueJson(plan.parameters[i], e.values[i]);
  return j;
}

SampleRunSettings ResolveRunSettings(const Family& family, const SampleRunSettings& cl,
                                     bool width_given, bool height_given) {
  SampleRunSettings run = cl;
  if (run.trackers.empty()) run.trackers = family.run.trackers;
  if (run.trackers.empty()) run.trackers = tracker::ListConfigurations();
  const std::vector<std::string> known = tracker::ListConfigurations();
  for (const std::string& name : run.trackers) {
    if (std::find(known.begin(), known.end(), name) != known.end()) continue;
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    throw InputError(SourceLocation{}, "--trackers", name,
                     "unknown tracker configuration; valid names: " + list);
  }
  if (!width_given) run.width_px = family.run.width_px.value_or(640);
  if (!height_given) run.height_px = family.run.height_px.value_or(360);
  if (!run.frames) run.frames = family.run.frames;
  // The settings are checked against the configurations before anything is planned.
  tracker::TrackerSetup setup = run.tracker_setup;
  setup.skip_absent_parts = true;
  tracker::CheckTrackerSetup(run.trackers, setup);
  return run;
}

PlanEntry MakeEntry(const Family& family, const SampleRunSettings& run,
                    const std::vector<std::optional<double>>& family_values,
                    std::optional<uint64_t> seed, size_t index) {
  scenario::Scenario s = ApplyParameters(family, family_values);
  sim::pipeline::SimulateOptions o;
  o.seed = seed;
  o.width_px = run.width_px;
  o.height_px = run.height_px;
  o.frames = run.frames;
  s = sim::pipeline::ApplyOverrides(s, o);
  PlanEntry e;
  e.index = index;
  e.seed = s.seed;
  e.scenario_yaml = scenario::EmitScenario(s);
  e.key = EntryKey(e.scenario_yaml, run);
  return e;
}

Plan ExpandPlan(const Family& family, const SampleRunSettings& run, const ExpandOptions& options) {
  Plan plan;
  plan.family = family.name;
  plan.family_file = family.source_file;
  plan.mode = options.mode == ExpandOptions::Mode::kGrid ? "grid" : "samples";
  plan.sweep_seed = options.mode == ExpandOptions::Mode::kGrid ? 0 : options.seed;
  plan.run = run;
  plan.parameters = family.parameters;
  const std::vector<std::vector<double>> samples =
      options.mode == ExpandOptions::Mode::kGrid ? ExpandGrid(family)
                                                 : DrawSamples(family, options.samples, options.seed);
  for (size_t k = 0; k < samples.size(); ++k) {
    std::vector<std::optional<double>> values(samples[k].begin(), samples[k].end());
    PlanEntry e;
    try {
      e = MakeEntry(family, run, values, std::nullopt, k);
    } catch (const InputError& err) {
      throw InputError(SourceLocation{family.source_file, 0, 0}, "sample " + std::to_string(k),
                       "", err.rule().empty() ? err.what() : (err.value() + ": " + err.rule()));
    }
    e.values = samples[k];
    plan.entries.push_back(std::move(e));
  }
  return plan;
}

json PlanToJson(const Plan& plan) {
  json j;
  j["format"] = "skytrack-sweep-plan";
  j["version"] = kPlanVersion;
  j["family"] = plan.family;
  j["family_file"] = plan.family_file;
  j["mode"] = plan.mode;
  j["seed"] = plan.sweep_seed;
  j["run"] = {{"trackers", plan.run.trackers},
              {"width_px", plan.run.width_px},
              {"height_px", plan.run.height_px},
              {"frames", plan.run.frames ? json(*plan.run.frames) : json()},
              {"tracker_setup", TrackerSetupToJson(plan.run.tracker_setup)},
              {"keep_images", plan.run.keep_images}};
  json params = json::array();
  for (const Parameter& p : plan.parameters) params.push_back(ParameterToJson(p));
  j["parameters"] = params;
  if (!plan.search.is_null()) j["search"] = plan.search;
  json samples = json::array();
  for (const PlanEntry& e : plan.entries)
    samples.push_back({{"index", e.index},
                       {"parameters", ValuesJson(plan, e)},
                       {"seed", e.seed},
                       {"key", e.key},
                       {"scenario", e.scenario_yaml}});
  j["samples"] = samples;
  return j;
}

Plan ReadPlan(const std::string& dir) {
  const std::string file = (fs::path(dir) / kPlanFile).string();
  CheckReadableFile(file);
  std::ifstream in(file);
  json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw InputError(file, "is not valid JSON (not a sweep plan, or cut short)");
  return PlanReader(file).Read(j);
}

void WritePlan(const std::string& dir, const Plan& plan) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, "cannot create the sweep folder: " + ec.message());
  WriteFileAtomically((fs::path(dir) / kPlanFile).string(), PlanToJson(plan).dump(1) + "\n");
}

}  // namespace skytrack::experiment
