// Sweeps: the plan file, one sample as a task, the local worker processes, the merge and the
// breaking-point search (docs/sweeps.md).
#include "experiment/sweep.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "core/progress.h"
#include "experiment/experiment.h"
#include "scenario/load.h"
#include "sim/pipeline/simulator.h"
#include "tracker/configurations.h"
#include "tracker/options.h"

extern char** environ;

namespace skytrack::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kPlanVersion = 1;

fs::path SampleDir(const std::string& dir, size_t index) {
  return fs::path(dir) / "samples" / std::to_string(index);
}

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
  for (const auto& s : run.tracker_settings) text += " " + s;
  text += "\nmodels_dir: " + run.models_dir + "\n";
  return Hash(text);
}

// "a=1, b=2.5" for messages.
std::string ValuesText(const Plan& plan, const PlanEntry& e) {
  std::string out;
  for (size_t i = 0; i < plan.parameters.size() && i < e.values.size(); ++i)
    out += (out.empty() ? "" : ", ") + plan.parameters[i].name + "=" + FormatValue(e.values[i]);
  return out;
}

// A value as JSON: integers of an integer parameter as JSON integers.
json ValueJson(const Parameter& p, double v) {
  if (p.domain.integer && std::fabs(v) < 9007199254740992.0) return json(static_cast<int64_t>(v));
  return json(v);
}

json ValuesJson(const Plan& plan, const PlanEntry& e) {
  json j = json::object();
  for (size_t i = 0; i < plan.parameters.size() && i < e.values.size(); ++i)
    j[plan.parameters[i].name] = ValueJson(plan.parameters[i], e.values[i]);
  return j;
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
    p.run.tracker_settings = Strings(run, "tracker_settings", "run");
    p.run.models_dir = String(run, "models_dir", "run");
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

// Sample statistics of one field: mean, standard deviation (n - 1; 0 for one value), min, max.
json Stats(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  const double n = static_cast<double>(v.size());
  const double mean = sum / n;
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return {{"n", v.size()},
          {"mean", mean},
          {"std", v.size() > 1 ? std::sqrt(ss / (n - 1)) : 0.0},
          {"min", *std::min_element(v.begin(), v.end())},
          {"max", *std::max_element(v.begin(), v.end())}};
}

// Per configuration, per field, the values of a set of samples.
using FieldValues = std::map<std::string, std::map<std::string, std::vector<double>>>;

json StatsOf(const FieldValues& values, const std::vector<std::string>& configurations) {
  json out = json::object();
  for (const std::string& c : configurations) {
    json metrics = json::object();
    size_t samples = 0;
    auto it = values.find(c);
    if (it != values.end())
      for (const auto& [field, v] : it->second) {
        metrics[field] = Stats(v);
        samples = std::max(samples, v.size());
      }
    out[c] = {{"samples", samples}, {"metrics", metrics}};
  }
  return out;
}

// A bin of parameter values: [lo, hi) for a continuous parameter (the last bin closed), the
// values lo..hi for an integer one (lo == hi: one value).
struct Bin {
  double lo = 0, hi = 0;
  bool inclusive = true;
};

// The bins of a parameter: one per value for a finite set of at most 12 values; for an integer
// range, 8 bins of ceil(count / 8) consecutive values; else 8 of equal width over [min, max].
std::vector<Bin> MakeBins(const Parameter& p) {
  const Domain& d = p.domain;
  if (d.Finite() && d.Count() <= 12) {
    std::vector<double> v = d.Values();
    std::sort(v.begin(), v.end());
    std::vector<Bin> bins;
    for (double x : v) bins.push_back({x, x, true});
    return bins;
  }
  constexpr int kBins = 8;
  std::vector<Bin> bins;
  if (d.is_range && d.integer) {
    const size_t count = d.Count();
    const size_t per = (count + kBins - 1) / kBins;
    for (size_t k = 0; k < count; k += per)
      bins.push_back({d.At(k), d.At(std::min(count, k + per) - 1), true});
    return bins;
  }
  double lo = d.min, hi = d.max;
  if (!d.is_range) {
    lo = *std::min_element(d.choices.begin(), d.choices.end());
    hi = *std::max_element(d.choices.begin(), d.choices.end());
  }
  if (lo == hi) return {{lo, hi, true}};
  for (int k = 0; k < kBins; ++k)
    bins.push_back({lo + (hi - lo) * k / kBins, k + 1 == kBins ? hi : lo + (hi - lo) * (k + 1) / kBins,
                    k + 1 == kBins});
  return bins;
}

int BinOf(const std::vector<Bin>& bins, double v) {
  for (size_t k = 0; k < bins.size(); ++k) {
    const Bin& b = bins[k];
    if (v >= b.lo && (v < b.hi || (b.inclusive && v <= b.hi))) return static_cast<int>(k);
  }
  return -1;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string Num(double v) { return FormatNumber(v); }

// Starts `argv` with stdin from /dev/null and stdout + stderr into `log`; -1 when it cannot.
pid_t Spawn(const std::vector<std::string>& argv, const fs::path& log, std::string* error) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    *error = "cannot start the worker " + argv[0] + ": " + std::strerror(rc);
    return -1;
  }
  return pid;
}

void WriteFailedResult(const std::string& dir, const Plan& plan, const PlanEntry& e,
                       const std::string& error) {
  json r = {{"index", e.index}, {"key", e.key}, {"status", "failed"}, {"error", error},
            {"parameters", ValuesJson(plan, e)}, {"seed", e.seed}};
  fs::create_directories(SampleDir(dir, e.index));
  WriteFileAtomically((SampleDir(dir, e.index) / kResultFile).string(), r.dump(2) + "\n");
}

std::string RangeText(const Parameter& p) {
  const Domain& d = p.domain;
  if (!d.is_range) {
    std::string s;
    for (double c : d.choices) s += (s.empty() ? "" : ", ") + FormatValue(c);
    return "{" + s + "}";
  }
  return "[" + FormatValue(d.min) + ", " + FormatValue(d.max) + "]";
}

}  // namespace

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
  tracker::TrackerSetup setup;
  for (const std::string& s : run.tracker_settings)
    setup.settings.push_back(tracker::ParseOptionSetting(s, SourceLocation{"--set", 0, 0}));
  setup.models_dir = run.models_dir;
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
              {"tracker_settings", plan.run.tracker_settings},
              {"models_dir", plan.run.models_dir},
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

SampleState ReadSampleResult(const std::string& dir, const PlanEntry& entry, json* result) {
  const fs::path file = SampleDir(dir, entry.index) / kResultFile;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return SampleState::kMissing;
  std::ifstream in(file);
  json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return SampleState::kMissing;
  if (!j.contains("index") || j["index"] != entry.index || !j.contains("key") || j["key"] != entry.key ||
      !j.contains("status") || !j["status"].is_string())
    return SampleState::kMissing;
  const std::string status = j["status"].get<std::string>();
  SampleState state = SampleState::kMissing;
  if (status == "ok" && j.contains("scores") && j["scores"].is_object() &&
      j["scores"].contains("configurations") && j["scores"]["configurations"].is_object())
    state = SampleState::kOk;
  if (status == "failed" && j.contains("error") && j["error"].is_string()) state = SampleState::kFailed;
  if (state != SampleState::kMissing && result) *result = std::move(j);
  return state;
}

namespace {

// --index must name a sample of the plan.
void CheckSampleIndex(const std::string& dir, const Plan& plan, size_t index) {
  if (index >= plan.entries.size())
    throw InputError(SourceLocation{"--index", 0, 0}, "", std::to_string(index),
                     "must be below " + std::to_string(plan.entries.size()) +
                         " (the number of samples in " + (fs::path(dir) / kPlanFile).string() + ")");
}

}  // namespace

bool RunSampleTask(const std::string& dir, size_t index) {
  const Plan plan = ReadPlan(dir);
  CheckSampleIndex(dir, plan, index);
  const PlanEntry& e = plan.entries[index];
  const fs::path sample_dir = SampleDir(dir, index);
  std::error_code ec;
  fs::create_directories(sample_dir, ec);
  if (ec) throw InputError(sample_dir.string(), "cannot create the sample folder: " + ec.message());
  RemoveFileIfPresent((sample_dir / kResultFile).string());
  json r = {{"index", e.index}, {"key", e.key}, {"parameters", ValuesJson(plan, e)}, {"seed", e.seed}};
  try {
    const std::string source = (fs::path(dir) / kPlanFile).string() + ": samples[" + std::to_string(index) + "]";
    const scenario::Scenario s = scenario::ParseScenario(e.scenario_yaml, source, dir);
    RunOptions o;
    o.trackers = plan.run.trackers;
    o.tracker_settings = plan.run.tracker_settings;
    o.models_dir = plan.run.models_dir;
    o.quiet = true;
    const RunReport report = RunScenario(s, o, (sample_dir / "run").string());
    if (!plan.run.keep_images) fs::remove_all(sample_dir / "run" / "sequence" / "img1", ec);
    r["status"] = "ok";
    r["scores"] = ScoresToJson(report);
  } catch (const std::exception& ex) {
    r["status"] = "failed";
    r["error"] = ex.what();
  }
  WriteFileAtomically((sample_dir / kResultFile).string(), r.dump(1) + "\n");
  return r["status"] == "ok";
}

bool RecordSampleFailure(const std::string& dir, size_t index, const std::string& error) {
  const Plan plan = ReadPlan(dir);
  CheckSampleIndex(dir, plan, index);
  const PlanEntry& e = plan.entries[index];
  if (ReadSampleResult(dir, e) != SampleState::kMissing) return false;
  WriteFailedResult(dir, plan, e, error);
  return true;
}

std::vector<size_t> SamplesToRun(const std::string& dir, const Plan& plan) {
  std::vector<size_t> out;
  for (const PlanEntry& e : plan.entries)
    if (ReadSampleResult(dir, e) != SampleState::kOk) out.push_back(e.index);
  return out;
}

size_t RunWorkers(const std::string& dir, const Plan& plan, const std::vector<size_t>& indices,
                  const WorkerCommand& command, const WorkerOptions& options) {
  if (indices.empty()) return 0;
  Progress progress(options.progress_label, "samples", ProgressStyleFor(options.quiet));
  const size_t jobs = static_cast<size_t>(std::max(1, options.jobs));
  std::map<pid_t, size_t> running;
  size_t next = 0, done = 0, failed = 0;

  // After a sample's worker ended (or could not start): its result, reported when failed.
  auto finish = [&](size_t k, const std::string& no_result_reason) {
    const PlanEntry& e = plan.entries.at(k);
    json r;
    SampleState state = ReadSampleResult(dir, e, &r);
    if (state == SampleState::kMissing) {
      WriteFailedResult(dir, plan, e, no_result_reason);
      r = {{"error", no_result_reason}};
      state = SampleState::kFailed;
    }
    if (state == SampleState::kFailed) {
      ++failed;
      std::cerr << options.progress_label << ": sample " << k;
      const std::string values = ValuesText(plan, e);
      if (!values.empty()) std::cerr << " (" << values << ")";
      std::cerr << ": failed: " << r["error"].get<std::string>() << '\n';
    }
    progress.Update(static_cast<long>(++done), static_cast<long>(indices.size()));
  };

  while (next < indices.size() || !running.empty()) {
    while (running.size() < jobs && next < indices.size()) {
      const size_t k = indices[next++];
      const fs::path sample_dir = SampleDir(dir, k);
      std::error_code ec;
      fs::create_directories(sample_dir, ec);
      std::string error;
      const pid_t pid = ec ? -1 : Spawn(command(k), sample_dir / "log.txt", &error);
      if (ec) error = "cannot create " + sample_dir.string() + ": " + ec.message();
      if (pid < 0) {
        finish(k, error);
        continue;
      }
      running[pid] = k;
    }
    if (running.empty()) continue;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;  // not one of ours
    const size_t k = it->second;
    running.erase(it);
    std::string why;
    if (WIFSIGNALED(status))
      why = "the worker was killed by signal " + std::to_string(WTERMSIG(status));
    else
      why = "the worker exited with status " + std::to_string(WEXITSTATUS(status));
    finish(k, why + " without a result; see " + (SampleDir(dir, k) / "log.txt").string());
  }
  return failed;
}

std::map<std::string, double> NumericFields(const json& metrics) {
  std::map<std::string, double> out;
  std::function<void(const json&, const std::string&)> walk = [&](const json& j, const std::string& prefix) {
    for (const auto& [key, value] : j.items()) {
      const std::string name = prefix.empty() ? key : prefix + "." + key;
      if (value.is_object()) walk(value, name);
      else if (value.is_number() && std::isfinite(value.get<double>())) out[name] = value.get<double>();
    }
  };
  if (metrics.is_object()) walk(metrics, "");
  return out;
}

json MergeSweep(const std::string& dir, const Plan& plan) {
  json summary;
  summary["family"] = plan.family;
  summary["family_file"] = plan.family_file;
  summary["mode"] = plan.mode;
  summary["width_px"] = plan.run.width_px;
  summary["height_px"] = plan.run.height_px;
  summary["configurations_run"] = plan.run.trackers;
  json params = json::array();
  for (const Parameter& p : plan.parameters) params.push_back(ParameterToJson(p));
  summary["parameters"] = params;

  FieldValues all;
  std::vector<std::vector<Bin>> bins;
  std::vector<std::vector<FieldValues>> binned;
  std::vector<std::vector<size_t>> bin_samples;
  for (const Parameter& p : plan.parameters) {
    bins.push_back(MakeBins(p));
    binned.emplace_back(bins.back().size());
    bin_samples.emplace_back(bins.back().size(), 0);
  }
  json failed = json::array(), missing = json::array(), per_sample = json::array();
  size_t ok = 0;
  for (const PlanEntry& e : plan.entries) {
    json r;
    const SampleState state = ReadSampleResult(dir, e, &r);
    if (state == SampleState::kMissing) {
      missing.push_back(e.index);
      continue;
    }
    if (state == SampleState::kFailed) {
      failed.push_back({{"index", e.index}, {"parameters", ValuesJson(plan, e)}, {"seed", e.seed},
                        {"error", r["error"]}});
      continue;
    }
    ++ok;
    for (const auto& [config, metrics] : r["scores"]["configurations"].items()) {
      const std::map<std::string, double> fields = NumericFields(metrics);
      for (const auto& [name, v] : fields) all[config][name].push_back(v);
      for (size_t i = 0; i < plan.parameters.size(); ++i) {
        const int b = BinOf(bins[i], e.values[i]);
        if (b < 0) continue;
        for (const auto& [name, v] : fields) binned[i][static_cast<size_t>(b)][config][name].push_back(v);
      }
    }
    for (size_t i = 0; i < plan.parameters.size(); ++i) {
      const int b = BinOf(bins[i], e.values[i]);
      if (b >= 0) ++bin_samples[i][static_cast<size_t>(b)];
    }
  }
  summary["samples"] = plan.entries.size();
  summary["ok"] = ok;
  summary["failed"] = failed;
  summary["missing"] = missing;
  summary["configurations"] = StatsOf(all, plan.run.trackers);
  json by_parameter = json::array();
  for (size_t i = 0; i < plan.parameters.size(); ++i) {
    json list = json::array();
    for (size_t b = 0; b < bins[i].size(); ++b)
      list.push_back({{"lo", ValueJson(plan.parameters[i], bins[i][b].lo)},
                      {"hi", ValueJson(plan.parameters[i], bins[i][b].hi)},
                      {"hi_included", bins[i][b].inclusive},
                      {"samples", bin_samples[i][b]},
                      {"configurations", StatsOf(binned[i][b], plan.run.trackers)}});
    by_parameter.push_back({{"parameter", plan.parameters[i].name}, {"bins", list}});
  }
  summary["bins"] = by_parameter;
  return summary;
}

void WriteMerge(const std::string& dir, const Plan& plan, const json& summary) {
  const fs::path out(dir);
  WriteFileAtomically((out / kSummaryFile).string(), summary.dump(1) + "\n");

  // summary.csv: one row per configuration, parameter bin ("" overall) and metric.
  std::ostringstream csv;
  csv << "configuration,parameter,bin_lo,bin_hi,metric,n,mean,std,min,max\n";
  auto rows = [&](const json& configs, const std::string& param, const std::string& lo,
                  const std::string& hi) {
    for (const std::string& c : plan.run.trackers) {
      if (!configs.contains(c)) continue;
      for (const auto& [metric, s] : configs[c]["metrics"].items())
        csv << CsvField(c) << ',' << CsvField(param) << ',' << lo << ',' << hi << ','
            << CsvField(metric) << ',' << s["n"].get<size_t>() << ',' << Num(s["mean"].get<double>())
            << ',' << Num(s["std"].get<double>()) << ',' << Num(s["min"].get<double>()) << ','
            << Num(s["max"].get<double>()) << '\n';
    }
  };
  rows(summary["configurations"], "", "", "");
  for (const auto& p : summary["bins"])
    for (const auto& b : p["bins"])
      rows(b["configurations"], p["parameter"].get<std::string>(), Num(b["lo"].get<double>()),
           Num(b["hi"].get<double>()));
  WriteFileAtomically((out / kSummaryCsvFile).string(), csv.str());

  // samples.csv: one row per sample and configuration, every numeric field a column.
  std::set<std::string> columns;
  std::vector<std::pair<const PlanEntry*, json>> results;
  for (const PlanEntry& e : plan.entries) {
    json r;
    if (ReadSampleResult(dir, e, &r) == SampleState::kMissing) r = {{"status", "missing"}};
    if (r["status"] == "ok")
      for (const auto& [config, metrics] : r["scores"]["configurations"].items())
        for (const auto& [name, v] : NumericFields(metrics)) columns.insert(name);
    results.emplace_back(&e, std::move(r));
  }
  std::ostringstream s;
  s << "index,status,seed";
  for (const Parameter& p : plan.parameters) s << ',' << CsvField(p.name);
  s << ",configuration";
  for (const std::string& c : columns) s << ',' << CsvField(c);
  s << ",error\n";
  for (const auto& item : results) {
    const PlanEntry* e = item.first;
    const json& r = item.second;
    auto head = [&] {
      s << e->index << ',' << r["status"].get<std::string>() << ',' << e->seed;
      for (double v : e->values) s << ',' << Num(v);
    };
    if (r["status"] != "ok") {
      head();
      s << ',';
      for (size_t k = 0; k < columns.size(); ++k) s << ',';
      s << ',' << CsvField(r.contains("error") ? r["error"].get<std::string>() : "") << '\n';
      continue;
    }
    for (const std::string& c : plan.run.trackers) {
      if (!r["scores"]["configurations"].contains(c)) continue;
      const std::map<std::string, double> fields = NumericFields(r["scores"]["configurations"][c]);
      head();
      s << ',' << CsvField(c);
      for (const std::string& col : columns) {
        s << ',';
        const auto it = fields.find(col);
        if (it != fields.end()) s << Num(it->second);
      }
      s << ",\n";
    }
  }
  WriteFileAtomically((out / kSamplesCsvFile).string(), s.str());
}

void PrintSummary(std::ostream& out, const json& summary, const std::string& bin_metric) {
  char buf[512];
  out << "sweep " << summary["family"].get<std::string>() << ": " << summary["samples"].get<size_t>()
      << " samples (" << summary["ok"].get<size_t>() << " ok, " << summary["failed"].size()
      << " failed, " << summary["missing"].size() << " missing) at " << summary["width_px"].get<int>()
      << "x" << summary["height_px"].get<int>() << "; mean ± sd over the ok samples\n";
  size_t w = 13;
  for (const auto& [c, v] : summary["configurations"].items()) w = std::max(w, c.size());
  const std::vector<std::pair<std::string, std::string>> columns = {
      {"HOTA", "HOTA"}, {"IDF1", "IDF1"}, {"MOTA", "MOTA"}, {"IDSW", "IDSW"}, {"EAO_oUID", "EAO oUID"}};
  std::snprintf(buf, sizeof buf, "%-*s %7s", static_cast<int>(w), "configuration", "samples");
  out << buf;
  for (const auto& [key, title] : columns) {
    std::snprintf(buf, sizeof buf, " %15s", title.c_str());
    out << buf;
  }
  out << '\n';
  for (const std::string& c : summary["configurations_run"].get<std::vector<std::string>>()) {
    const json& cj = summary["configurations"][c];
    std::snprintf(buf, sizeof buf, "%-*s %7zu", static_cast<int>(w), c.c_str(), cj["samples"].get<size_t>());
    out << buf;
    for (const auto& [key, title] : columns) {
      if (!cj["metrics"].contains(key)) {
        std::snprintf(buf, sizeof buf, " %15s", "-");
      } else {
        const json& s = cj["metrics"][key];
        std::snprintf(buf, sizeof buf, " %7.3f ± %5.3f", s["mean"].get<double>(), s["std"].get<double>());
      }
      out << buf;
    }
    out << '\n';
  }
  for (const auto& p : summary["bins"]) {
    out << "\n" << bin_metric << " (mean) by " << p["parameter"].get<std::string>() << ":\n";
    std::snprintf(buf, sizeof buf, "%-21s %7s", "bin", "samples");
    out << buf;
    for (const std::string& c : summary["configurations_run"].get<std::vector<std::string>>()) {
      std::snprintf(buf, sizeof buf, " %*s", static_cast<int>(std::max<size_t>(8, c.size())), c.c_str());
      out << buf;
    }
    out << '\n';
    for (const auto& b : p["bins"]) {
      const double lo = b["lo"].get<double>(), hi = b["hi"].get<double>();
      const std::string label = lo == hi                  ? Num(lo)
                                : b["hi_included"].get<bool>() ? "[" + Num(lo) + ", " + Num(hi) + "]"
                                                               : "[" + Num(lo) + ", " + Num(hi) + ")";
      std::snprintf(buf, sizeof buf, "%-21s %7zu", label.c_str(), b["samples"].get<size_t>());
      out << buf;
      for (const std::string& c : summary["configurations_run"].get<std::vector<std::string>>()) {
        const int cw = static_cast<int>(std::max<size_t>(8, c.size()));
        const json& m = b["configurations"][c]["metrics"];
        if (m.contains(bin_metric))
          std::snprintf(buf, sizeof buf, " %*.3f", cw, m[bin_metric]["mean"].get<double>());
        else
          std::snprintf(buf, sizeof buf, " %*s", cw, "-");
        out << buf;
      }
      out << '\n';
    }
  }
  for (const auto& f : summary["failed"]) {
    out << "failed: sample " << f["index"].get<size_t>();
    std::string values;
    for (const auto& [k, v] : f["parameters"].items()) values += (values.empty() ? "" : ", ") + k + "=" + Num(v.get<double>());
    if (!values.empty()) out << " (" << values << ")";
    out << ": " << f["error"].get<std::string>() << '\n';
  }
  for (const auto& k : summary["missing"])
    out << "missing: sample " << k.get<size_t>() << ": no result (not run yet, or its worker was killed "
        << "before it could write one)\n";
}

json RunSearch(const Family& family, const SampleRunSettings& run, const SearchOptions& options,
               const std::string& dir, const WorkerCommand& command, const WorkerOptions& workers) {
  const int pi = FindParameter(family, options.parameter);
  if (pi < 0) {
    std::string names;
    for (const Parameter& p : family.parameters) names += (names.empty() ? "" : ", ") + p.name;
    throw InputError(SourceLocation{"--search", 0, 0}, "", options.parameter,
                     "not a parameter of " + family.source_file + " (its parameters: " + names + ")");
  }
  const Parameter& p = family.parameters[static_cast<size_t>(pi)];
  if (p.knob == Knob::kPath && p.path == "seed")
    throw InputError(SourceLocation{"--search", 0, 0}, "", options.parameter,
                     "the seed is what each probe repeats over (--search-seeds); search another parameter");
  if (options.seeds < 1)
    throw InputError(SourceLocation{"--search-seeds", 0, 0}, "", std::to_string(options.seeds), "must be >= 1");
  std::vector<double> values;
  if (p.domain.Finite()) {
    values = p.domain.Values();
  } else {
    const size_t n = std::max<size_t>(2, options.continuous_points);
    for (size_t k = 0; k < n; ++k)
      values.push_back(std::strtod(FormatNumber(p.domain.min + (p.domain.max - p.domain.min) *
                                                                   static_cast<double>(k) /
                                                                   static_cast<double>(n - 1)).c_str(),
                                   nullptr));
  }
  const uint64_t first_seed = options.first_seed.value_or(family.base.seed);
  std::vector<uint64_t> seeds;
  for (int k = 0; k < options.seeds; ++k) seeds.push_back(first_seed + static_cast<uint64_t>(k));

  Plan plan;
  plan.family = family.name;
  plan.family_file = family.source_file;
  plan.mode = "search";
  plan.sweep_seed = first_seed;
  plan.run = run;
  plan.parameters = {p};
  plan.search = {{"parameter", p.name}, {"target", options.target.Text()}, {"seeds", seeds},
                 {"values", values}};

  std::map<std::pair<size_t, size_t>, size_t> entry_of;  // (value index, seed index) -> sample
  std::map<std::string, Bisection> searches;
  std::map<std::string, std::string> errors;
  std::map<std::string, json> probes;  // configuration -> list of probes
  for (const std::string& c : run.trackers) {
    searches.emplace(c, Bisection(values.size()));
    probes[c] = json::array();
  }
  for (int round = 1;; ++round) {
    std::map<std::string, std::vector<size_t>> pending;
    std::set<size_t> wanted;
    for (auto& [c, b] : searches) {
      if (errors.count(c)) continue;
      pending[c] = b.Pending();
      wanted.insert(pending[c].begin(), pending[c].end());
    }
    if (wanted.empty()) break;
    std::vector<size_t> to_run;
    for (size_t vi : wanted)
      for (size_t si = 0; si < seeds.size(); ++si) {
        if (!entry_of.count({vi, si})) {
          std::vector<std::optional<double>> fv(family.parameters.size());
          fv[static_cast<size_t>(pi)] = values[vi];
          PlanEntry e = MakeEntry(family, run, fv, seeds[si], plan.entries.size());
          e.values = {values[vi]};
          entry_of[{vi, si}] = e.index;
          plan.entries.push_back(std::move(e));
        }
        const size_t k = entry_of[{vi, si}];
        if (ReadSampleResult(dir, plan.entries[k]) != SampleState::kOk) to_run.push_back(k);
      }
    WritePlan(dir, plan);
    WorkerOptions w = workers;
    w.progress_label = "search round " + std::to_string(round);
    RunWorkers(dir, plan, to_run, command, w);

    for (size_t vi : wanted) {
      // The probe's results on every seed, or the first failure.
      std::vector<json> results;
      std::string failure;
      for (size_t si = 0; si < seeds.size(); ++si) {
        const PlanEntry& e = plan.entries[entry_of[{vi, si}]];
        json r;
        if (ReadSampleResult(dir, e, &r) != SampleState::kOk) {
          if (failure.empty())
            failure = "sample " + std::to_string(e.index) + " (" + p.name + "=" + FormatValue(values[vi]) +
                      ", seed " + std::to_string(e.seed) + ") failed: " +
                      (r.contains("error") ? r["error"].get<std::string>() : "no result");
          continue;
        }
        results.push_back(std::move(r));
      }
      for (auto& [c, list] : pending) {
        if (std::find(list.begin(), list.end(), vi) == list.end() || errors.count(c)) continue;
        if (!failure.empty()) {
          errors[c] = failure;
          continue;
        }
        double sum = 0;
        for (const json& r : results) {
          const std::map<std::string, double> fields = NumericFields(r["scores"]["configurations"][c]);
          const auto it = fields.find(options.target.metric);
          if (it == fields.end()) {
            std::string names;
            for (const auto& [name, v] : fields) names += (names.empty() ? "" : ", ") + name;
            throw InputError(SourceLocation{"--target", 0, 0}, "", options.target.metric,
                             "not a numeric field of the scores (fields: " + names + ")");
          }
          sum += it->second;
        }
        const double mean = sum / static_cast<double>(results.size());
        const bool pass = options.target.Met(mean);
        probes[c].push_back({{"value", values[vi]}, {"mean", mean}, {"pass", pass}});
        searches.at(c).Record(vi, pass);
      }
    }
  }

  json doc;
  doc["family"] = family.name;
  doc["family_file"] = family.source_file;
  doc["parameter"] = p.name;
  doc["range"] = RangeText(p);
  doc["values"] = values.size();
  doc["target"] = options.target.Text();
  doc["seeds"] = seeds;
  doc["width_px"] = run.width_px;
  doc["height_px"] = run.height_px;
  doc["configurations_run"] = run.trackers;
  json configs = json::object();
  for (const std::string& c : run.trackers) {
    const Bisection& b = searches.at(c);
    json r;
    r["probes"] = probes[c];
    if (errors.count(c)) {
      r["outcome"] = "error";
      r["error"] = errors[c];
    } else if (b.outcome() == Bisection::Outcome::kAllPass) {
      r["outcome"] = "meets_everywhere";
    } else if (b.outcome() == Bisection::Outcome::kAllFail) {
      r["outcome"] = "fails_everywhere";
    } else {
      r["outcome"] = "boundary";
      r["passes"] = b.passes_low() ? "below" : "above";
      r["last_pass"] = values[b.last_pass()];
      r["first_fail"] = values[b.first_fail()];
    }
    configs[c] = r;
  }
  doc["configurations"] = configs;
  WriteFileAtomically((fs::path(dir) / kSearchFile).string(), doc.dump(1) + "\n");
  return doc;
}

void PrintSearch(std::ostream& out, const json& s) {
  out << "breaking points of " << s["family"].get<std::string>() << ": " << s["parameter"].get<std::string>()
      << " over " << s["range"].get<std::string>() << " (" << s["values"].get<size_t>()
      << " values), target " << s["target"].get<std::string>() << " on the mean over seeds";
  for (const auto& seed : s["seeds"]) out << ' ' << seed.get<uint64_t>();
  out << " at " << s["width_px"].get<int>() << "x" << s["height_px"].get<int>() << "\n";
  size_t w = 13;
  for (const auto& [c, v] : s["configurations"].items()) w = std::max(w, c.size());
  char buf[256];
  for (const std::string& c : s["configurations_run"].get<std::vector<std::string>>()) {
    const json& r = s["configurations"][c];
    const std::string outcome = r["outcome"].get<std::string>();
    std::string text;
    if (outcome == "error") {
      text = "no answer: " + r["error"].get<std::string>();
    } else if (outcome == "meets_everywhere") {
      text = "meets the target over the whole range";
    } else if (outcome == "fails_everywhere") {
      text = "fails the target over the whole range";
    } else if (r["passes"] == "below") {
      text = "meets the target up to " + Num(r["last_pass"].get<double>()) + ", fails from " +
             Num(r["first_fail"].get<double>());
    } else {
      text = "fails up to " + Num(r["first_fail"].get<double>()) + ", meets the target from " +
             Num(r["last_pass"].get<double>());
    }
    std::snprintf(buf, sizeof buf, "%-*s %3zu probes  ", static_cast<int>(w), c.c_str(), r["probes"].size());
    out << buf << text << '\n';
  }
}

}  // namespace skytrack::experiment
