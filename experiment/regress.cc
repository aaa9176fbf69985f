#include "experiment/regress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>

#include "core/error.h"
#include "core/file_io.h"
#include "eval/evaluate.h"
#include "tracker/configurations.h"

namespace skytrack::experiment {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Bad(const std::string& file, const std::string& key_path,
                      const nlohmann::json& value, const std::string& rule) {
  throw InputError(SourceLocation{file, 0, 0}, key_path, value.is_null() ? "" : value.dump(), rule);
}

bool IsNumber(const nlohmann::json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

bool IsComparedMetric(const std::string& metric) {
  const auto& known = RegressionMetrics();
  return std::find(known.begin(), known.end(), metric) != known.end() || metric == kClosedLoopMetric;
}

nlohmann::json ParseJsonFile(const std::string& path, const std::string& what) {
  CheckReadableFile(path);
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open " + what + " file");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, what + " is not valid JSON: " + e.what());
  }
}

// One metric of a seeded baseline: {"mean", "ci95", "values"} with one value per seed and the
// mean theirs (a hand edit of one without the other is caught).
void ValidateSeedMetric(const nlohmann::json& v, size_t seeds, const std::string& file,
                        const std::string& path) {
  if (!v.is_object()) Bad(file, path, v, "must be an object {\"mean\", \"ci95\", \"values\"} (the baseline has seeds)");
  for (const auto& [key, value] : v.items())
    if (key != "mean" && key != "ci95" && key != "values")
      Bad(file, path + "." + key, nullptr, "unknown key (expected mean, ci95, values)");
  for (const char* key : {"mean", "ci95", "values"})
    if (!v.contains(key)) Bad(file, path + "." + key, nullptr, "required key missing");
  if (!IsNumber(v["mean"])) Bad(file, path + ".mean", v["mean"], "must be a number");
  if (!IsNumber(v["ci95"]) || v["ci95"].get<double>() < 0)
    Bad(file, path + ".ci95", v["ci95"], "must be a number >= 0");
  const nlohmann::json& values = v["values"];
  if (!values.is_array() || values.size() != seeds)
    Bad(file, path + ".values", values,
        "must be an array of one number per seed (" + std::to_string(seeds) + ")");
  std::vector<double> xs;
  for (const auto& x : values) {
    if (!IsNumber(x)) Bad(file, path + ".values", x, "must be a number");
    xs.push_back(x.get<double>());
  }
  const SeedStats s = Summarise(xs);
  if (std::abs(s.mean - v["mean"].get<double>()) > 1e-9)
    Bad(file, path + ".mean", v["mean"], "must be the mean of values (" + std::to_string(s.mean) + ")");
  if (std::abs(s.ci95 - v["ci95"].get<double>()) > 1e-9)
    Bad(file, path + ".ci95", v["ci95"],
        "must be the 95 % interval of values' mean (" + std::to_string(s.ci95) + ")");
}

std::string SeedListText(const nlohmann::json& baseline) {
  return SeedsToString(baseline["seeds"].get<std::vector<uint64_t>>());
}

}  // namespace

const std::vector<std::string>& RegressionMetrics() {
  static const std::vector<std::string> kMetrics = {"EAO_oUID", "EAO_aUID", "HOTA", "IDF1", "MOTA"};
  return kMetrics;
}

MeasuredScores ScoresOf(const RunReport& report) {
  MeasuredScores scores;
  for (const auto& r : report.results) {
    const nlohmann::json m = eval::MetricsToJson(r.metrics);
    auto& e = scores[r.configuration];
    for (const std::string& k : RegressionMetrics()) e[k] = m.at(k).get<double>();
    if (r.closed_loop) e[kClosedLoopMetric] = r.closed_loop->time_on_target;
  }
  return scores;
}

MeasuredScores ScoresOf(const SeedRunReport& report) {
  MeasuredScores scores;
  for (const auto& [config, metrics] : report.values)
    for (const auto& [metric, values] : metrics)
      if (IsComparedMetric(metric) && !values.empty()) scores[config][metric] = Summarise(values).mean;
  return scores;
}

nlohmann::json BaselineEntry(const RunReport& report) {
  nlohmann::json entry = nlohmann::json::object();
  for (const auto& [config, metrics] : ScoresOf(report)) {
    nlohmann::json e = nlohmann::json::object();
    for (const auto& [k, v] : metrics) e[k] = v;
    entry[config] = e;
  }
  return entry;
}

nlohmann::json SeedBaselineEntry(const SeedRunReport& report) {
  nlohmann::json entry = nlohmann::json::object();
  for (const auto& [config, metrics] : report.values) {
    nlohmann::json e = nlohmann::json::object();
    for (const auto& [metric, values] : metrics) {
      if (!IsComparedMetric(metric) || values.empty()) continue;
      const SeedStats s = Summarise(values);
      e[metric] = {{"mean", s.mean}, {"ci95", s.ci95}, {"values", values}};
    }
    entry[config] = e;
  }
  return entry;
}

namespace {

// Compares measured scores with the baseline's entries of `scenario`: a failure when one is more
// than `tolerance(entry)` below the baseline value `value(entry)`.
std::vector<RegressionFailure> Compare(
    const std::string& scenario, const std::vector<std::string>& configurations,
    const MeasuredScores& measured, const nlohmann::json& baseline,
    const std::function<double(const nlohmann::json&)>& value,
    const std::function<std::string(const nlohmann::json&, double, double)>& why) {
  std::vector<RegressionFailure> failures;
  const auto& scenarios = baseline.at("scenarios");
  std::vector<std::string> order = RegressionMetrics();
  order.push_back(kClosedLoopMetric);
  for (const std::string& config : configurations) {
    if (!measured.count(config)) continue;
    const auto& metrics = measured.at(config);
    for (const std::string& k : order) {
      if (!metrics.count(k)) continue;
      RegressionFailure f{scenario, config, k, 0, metrics.at(k), ""};
      if (!scenarios.contains(scenario) || !scenarios[scenario].contains(config) ||
          !scenarios[scenario][config].contains(k)) {
        f.message = "no baseline value (rewrite the baseline with skytrack regress --update)";
        failures.push_back(f);
        continue;
      }
      const nlohmann::json& e = scenarios[scenario][config][k];
      f.baseline = value(e);
      const std::string message = why(e, f.measured, f.baseline);
      if (!message.empty()) {
        f.message = message;
        failures.push_back(f);
      }
    }
  }
  return failures;
}

}  // namespace

std::vector<RegressionFailure> CompareToBaseline(const RunReport& report,
                                                 const nlohmann::json& baseline) {
  const double margin = baseline.at("margin").get<double>();
  std::vector<std::string> configurations;
  for (const auto& r : report.results) configurations.push_back(r.configuration);
  return Compare(
      report.scenario_name, configurations, ScoresOf(report), baseline,
      [](const nlohmann::json& e) { return e.get<double>(); },
      [margin](const nlohmann::json&, double measured, double base) -> std::string {
        if (measured >= base - margin) return "";
        char buf[256];
        std::snprintf(buf, sizeof buf, "%.4f is more than %.4f below the baseline %.4f", measured,
                      margin, base);
        return buf;
      });
}

std::vector<RegressionFailure> CompareSeedsToBaseline(const SeedRunReport& report,
                                                      const nlohmann::json& baseline) {
  if (!baseline.contains("seeds") || baseline["seeds"].get<std::vector<uint64_t>>() != report.seeds)
    throw InputError("skytrack regress", "the run's seeds " + SeedsToString(report.seeds) +
                                             " are not the baseline's");
  const double margin = baseline.at("margin").get<double>();
  const std::string seeds = SeedListText(baseline);
  return Compare(
      report.scenario_name, report.configurations, ScoresOf(report), baseline,
      [](const nlohmann::json& e) { return e.at("mean").get<double>(); },
      [margin, seeds](const nlohmann::json& e, double measured, double base) -> std::string {
        const double ci95 = e.at("ci95").get<double>();
        const double tolerance = std::max(margin, ci95);
        if (measured >= base - tolerance) return "";
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "mean %.4f over seeds %s is more than %.4f (max of the margin %.4f and the "
                      "baseline's 95 %% interval %.4f) below the baseline mean %.4f",
                      measured, seeds.c_str(), tolerance, margin, ci95, base);
        return buf;
      });
}

void ValidateBaseline(const nlohmann::json& b, const std::string& file) {
  if (!b.is_object()) Bad(file, "(top level)", b, "must be a JSON object");
  for (const auto& [key, value] : b.items())
    if (key != "margin" && key != "width_px" && key != "height_px" && key != "scenarios" && key != "seeds")
      Bad(file, key, nullptr, "unknown key (expected margin, width_px, height_px, scenarios, seeds)");
  for (const char* key : {"margin", "width_px", "height_px", "scenarios"})
    if (!b.contains(key)) Bad(file, key, nullptr, "required key missing from the baseline");
  if (!IsNumber(b["margin"]) || b["margin"].get<double>() < 0 || b["margin"].get<double>() > 1)
    Bad(file, "margin", b["margin"], "must be a number in [0, 1]");
  for (const char* key : {"width_px", "height_px"})
    if (!b[key].is_number_integer() || b[key].get<int64_t>() < 16 || b[key].get<int64_t>() > 8192)
      Bad(file, key, b[key], "must be an integer in [16, 8192]");
  size_t seeds = 0;
  if (b.contains("seeds")) {
    const nlohmann::json& s = b["seeds"];
    const std::string rule = "must be a non-empty array of distinct integers >= 0 (the scenario seeds)";
    if (!s.is_array() || s.empty() || s.size() > kMaxSeeds) Bad(file, "seeds", s, rule);
    std::vector<uint64_t> list;
    for (const auto& x : s) {
      if (!x.is_number_unsigned() && !(x.is_number_integer() && x.get<int64_t>() >= 0))
        Bad(file, "seeds", x, rule);
      list.push_back(x.get<uint64_t>());
    }
    std::vector<uint64_t> sorted = list;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) Bad(file, "seeds", s, rule);
    seeds = list.size();
  }
  const nlohmann::json& scenarios = b["scenarios"];
  if (!scenarios.is_object()) Bad(file, "scenarios", scenarios, "must be an object");
  for (const auto& [scenario, configs] : scenarios.items()) {
    const std::string sp = "scenarios." + scenario;
    if (!configs.is_object()) Bad(file, sp, configs, "must be an object of configurations");
    for (const auto& [config, metrics] : configs.items()) {
      const std::string cp = sp + "." + config;
      if (!metrics.is_object()) Bad(file, cp, metrics, "must be an object of metrics");
      for (const std::string& m : RegressionMetrics())
        if (!metrics.contains(m)) Bad(file, cp + "." + m, nullptr, "required metric missing");
      for (const auto& [metric, value] : metrics.items()) {
        if (!IsComparedMetric(metric)) Bad(file, cp + "." + metric, nullptr, "unknown metric");
        if (seeds > 0) {
          ValidateSeedMetric(value, seeds, file, cp + "." + metric);
        } else if (!IsNumber(value)) {
          Bad(file, cp + "." + metric, value, "must be a number");
        }
      }
    }
  }
}

nlohmann::json ReadBaseline(const std::string& path) {
  const nlohmann::json b = ParseJsonFile(path, "baseline");
  ValidateBaseline(b, path);
  return b;
}

void ValidateFloors(const nlohmann::json& f, const std::string& file) {
  if (!f.is_object()) Bad(file, "(top level)", f, "must be a JSON object");
  for (const auto& [key, value] : f.items())
    if (key != "about" && key != "scenarios" && key != "breaking_points")
      Bad(file, key, nullptr, "unknown key (expected about, scenarios, breaking_points)");
  if (f.contains("about") && !f["about"].is_string()) Bad(file, "about", f["about"], "must be a string");
  if (f.contains("scenarios")) {
    const nlohmann::json& scenarios = f["scenarios"];
    if (!scenarios.is_object()) Bad(file, "scenarios", scenarios, "must be an object of scenarios");
    for (const auto& [scenario, configs] : scenarios.items()) {
      const std::string sp = "scenarios." + scenario;
      if (!configs.is_object() || configs.empty())
        Bad(file, sp, configs, "must be a non-empty object of configurations");
      for (const auto& [config, metrics] : configs.items()) {
        const std::string cp = sp + "." + config;
        if (!metrics.is_object() || metrics.empty())
          Bad(file, cp, metrics, "must be a non-empty object of metrics");
        for (const auto& [metric, value] : metrics.items()) {
          if (!IsComparedMetric(metric))
            Bad(file, cp + "." + metric, nullptr,
                "unknown metric (EAO_oUID, EAO_aUID, HOTA, IDF1, MOTA, time_on_target)");
          if (!IsNumber(value) || value.get<double>() < 0 || value.get<double>() > 1)
            Bad(file, cp + "." + metric, value, "must be a number in [0, 1]");
        }
      }
    }
  }
  if (f.contains("breaking_points")) {
    const nlohmann::json& bp = f["breaking_points"];
    if (!bp.is_object()) Bad(file, "breaking_points", bp, "must be an object of families");
    for (const auto& [family, e] : bp.items()) {
      const std::string fp = "breaking_points." + family;
      if (!e.is_object()) Bad(file, fp, e, "must be an object {parameter, target, configurations}");
      for (const auto& [key, value] : e.items())
        if (key != "parameter" && key != "target" && key != "configurations")
          Bad(file, fp + "." + key, nullptr, "unknown key (expected parameter, target, configurations)");
      for (const char* key : {"parameter", "target"})
        if (!e.contains(key) || !e[key].is_string() || e[key].get<std::string>().empty())
          Bad(file, fp + "." + key, e.contains(key) ? e[key] : nlohmann::json(), "must be a non-empty string");
      if (!e.contains("configurations") || !e["configurations"].is_object() || e["configurations"].empty())
        Bad(file, fp + ".configurations", e.contains("configurations") ? e["configurations"] : nlohmann::json(),
            "must be a non-empty object {CONFIGURATION: lowest value the target must still be met at}");
      for (const auto& [config, value] : e["configurations"].items())
        if (!IsNumber(value)) Bad(file, fp + ".configurations." + config, value, "must be a number");
    }
  }
}

nlohmann::json ReadFloors(const std::string& path) {
  const nlohmann::json f = ParseJsonFile(path, "floors");
  ValidateFloors(f, path);
  return f;
}

std::vector<RegressionFailure> CheckFloors(const std::string& scenario, const MeasuredScores& measured,
                                           const nlohmann::json& floors, const std::string& file) {
  std::vector<RegressionFailure> failures;
  if (!floors.contains("scenarios") || !floors["scenarios"].contains(scenario)) return failures;
  for (const auto& [config, metrics] : floors["scenarios"][scenario].items()) {
    for (const auto& [metric, floor] : metrics.items()) {
      RegressionFailure f{scenario, config, metric, floor.get<double>(), 0, ""};
      const auto c = measured.find(config);
      if (c == measured.end() || !c->second.count(metric)) {
        f.message = "has a floor in " + file + " but was not measured (a floor's configuration "
                    "must stay in the baseline)";
        failures.push_back(f);
        continue;
      }
      f.measured = c->second.at(metric);
      if (f.measured < f.baseline) {
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "%.4f is below its floor %.4f (%s): a headline figure fell; fix the change "
                      "or say so and lower the floor on purpose",
                      f.measured, f.baseline, file.c_str());
        f.message = buf;
        failures.push_back(f);
      }
    }
  }
  return failures;
}

RegressResult Regress(const std::vector<scenario::Scenario>& scenarios, const RegressOptions& o) {
  RegressResult result;
  const std::vector<std::string> registered = tracker::ListConfigurations();
  auto is_registered = [&](const std::string& n) {
    return std::find(registered.begin(), registered.end(), n) != registered.end();
  };
  nlohmann::json floors;
  if (!o.floors_path.empty()) floors = ReadFloors(o.floors_path);
  if (!o.update && !o.seeds.empty())
    throw InputError(SourceLocation{}, "--seeds", SeedsToString(o.seeds),
                     "only for --update (a check runs the baseline's own seeds)");
  nlohmann::json& baseline = result.baseline;
  std::error_code ec;
  if (!o.update || fs::exists(o.baseline_path, ec)) baseline = ReadBaseline(o.baseline_path);
  if (o.update) {
    // A new resolution or seed set starts a fresh baseline (scores of two do not mix); else keep it.
    const bool resized = baseline.is_object() &&
                         ((o.width_px && *o.width_px != baseline["width_px"].get<int>()) ||
                          (o.height_px && *o.height_px != baseline["height_px"].get<int>()));
    const bool reseeded =
        baseline.is_object() && !o.seeds.empty() &&
        (!baseline.contains("seeds") || baseline["seeds"].get<std::vector<uint64_t>>() != o.seeds);
    if (!baseline.is_object() || resized || reseeded) {
      const int width = o.width_px.value_or(baseline.is_object() ? baseline["width_px"].get<int>() : 0);
      const int height = o.height_px.value_or(baseline.is_object() ? baseline["height_px"].get<int>() : 0);
      if (width == 0 || height == 0)
        throw InputError("skytrack regress",
                         "--update of a new baseline needs --width and --height (the reduced "
                         "resolution to record)");
      const double margin = baseline.is_object() ? baseline["margin"].get<double>() : 0.02;
      baseline = {{"margin", o.margin.value_or(margin)}, {"width_px", width},
                  {"height_px", height}, {"scenarios", nlohmann::json::object()}};
      if (!o.seeds.empty()) baseline["seeds"] = o.seeds;
    }
    if (o.margin) baseline["margin"] = *o.margin;
    ValidateBaseline(baseline, "skytrack regress --update");
  }
  const int width = baseline["width_px"].get<int>(), height = baseline["height_px"].get<int>();
  const std::vector<uint64_t> seeds =
      baseline.contains("seeds") ? baseline["seeds"].get<std::vector<uint64_t>>() : std::vector<uint64_t>{};
  if (o.update) {
    // A baseline holds the configurations as registered, with the shipped models.
    constexpr const char* kRule = "--update records the configurations as registered: check with "
                                  "tracker settings, or update without them";
    if (!o.tracker_setup.settings.empty()) {
      const tracker::OptionSetting& first = o.tracker_setup.settings.front();
      throw InputError(first.where, first.key, first.value, kRule);
    }
    if (!o.tracker_setup.models_dir.empty())
      throw InputError(SourceLocation{"--models", 0, 0}, "", o.tracker_setup.models_dir, kRule);
  }

  nlohmann::json updated = baseline;
  for (const scenario::Scenario& s : scenarios) {
    RunOptions run;
    run.width_px = width;
    run.height_px = height;
    run.quiet = o.quiet;
    run.tracker_setup = o.tracker_setup;
    const nlohmann::json* entry =
        baseline["scenarios"].contains(s.name) ? &baseline["scenarios"][s.name] : nullptr;
    if (o.update) {
      run.trackers = registered;
    } else if (!entry) {
      result.failures.push_back({s.name, "", "", 0, 0,
                                 "scenario not in the baseline (add it with skytrack regress --update)"});
      continue;
    } else {
      // The baseline's configurations; registered ones it lacks are reported, not failed.
      for (const auto& [config, metrics] : entry->items()) {
        if (is_registered(config)) {
          run.trackers.push_back(config);
        } else {
          result.failures.push_back({s.name, config, "", 0, 0,
                                     "in the baseline but not a registered configuration"});
        }
      }
      for (const std::string& n : registered)
        if (!entry->contains(n)) result.not_in_baseline.push_back({s.name, n});
      if (run.trackers.empty()) continue;
    }
    const std::string dir = (fs::path(o.out_dir) / s.name).string();
    MeasuredScores measured;
    std::string name;
    nlohmann::json fresh;
    std::vector<RegressionFailure> f;
    if (seeds.empty()) {
      RunReport report = RunScenario(s, run, dir);
      name = report.scenario_name;
      measured = ScoresOf(report);
      if (o.update) fresh = BaselineEntry(report);
      else f = CompareToBaseline(report, baseline);
      result.reports.push_back(std::move(report));
    } else {
      SeedRunReport report = RunSeeds(s, run, seeds, dir);
      name = report.scenario_name;
      measured = ScoresOf(report);
      if (o.update) fresh = SeedBaselineEntry(report);
      else f = CompareSeedsToBaseline(report, baseline);
      result.seed_reports.push_back(std::move(report));
    }
    if (!floors.is_null()) {
      const auto ff = CheckFloors(name, measured, floors, o.floors_path);
      f.insert(f.end(), ff.begin(), ff.end());
    }
    result.failures.insert(result.failures.end(), f.begin(), f.end());
    if (o.update) {
      nlohmann::json& kept = updated["scenarios"][name];
      if (!kept.is_object()) kept = nlohmann::json::object();
      for (const auto& [config, metrics] : fresh.items()) kept[config] = metrics;
    }
  }
  if (o.update) {
    result.baseline = updated;
    // A floor that fell stops the update: the baseline is not rewritten over a lost headline figure.
    if (result.failures.empty()) WriteFileAtomically(o.baseline_path, updated.dump(2) + "\n");
  }
  return result;
}

std::string HeadlineTable(const RegressResult& result) {
  struct Column {
    std::string scenario;
    MeasuredScores mean, ci95;
    std::vector<std::string> configurations;
  };
  std::vector<Column> columns;
  for (const RunReport& r : result.reports) {
    Column c{r.scenario_name, ScoresOf(r), {}, {}};
    for (const auto& x : r.results) c.configurations.push_back(x.configuration);
    columns.push_back(c);
  }
  for (const SeedRunReport& r : result.seed_reports) {
    Column c{r.scenario_name, ScoresOf(r), {}, r.configurations};
    for (const auto& [config, metrics] : r.values)
      for (const auto& [metric, values] : metrics) c.ci95[config][metric] = Summarise(values).ci95;
    columns.push_back(c);
  }
  std::vector<std::string> rows;
  for (const Column& c : columns)
    for (const std::string& name : c.configurations)
      if (std::find(rows.begin(), rows.end(), name) == rows.end()) rows.push_back(name);
  rows = tracker::InPaperOrder(rows);
  std::string out = "| configuration |";
  for (const Column& c : columns) out += " `" + c.scenario + "` |";
  out += "\n|---|";
  for (size_t i = 0; i < columns.size(); ++i) out += "---|";
  out += "\n";
  char buf[160];
  for (const std::string& name : rows) {
    out += "| `" + name + "` |";
    for (const Column& c : columns) {
      if (!c.mean.count(name)) {
        out += " - |";
        continue;
      }
      const auto& m = c.mean.at(name);
      if (c.ci95.count(name)) {
        const auto& h = c.ci95.at(name);
        std::snprintf(buf, sizeof buf, " %.3f +- %.3f (HOTA %.3f, IDF1 %.3f) |", m.at("EAO_oUID"),
                      h.at("EAO_oUID"), m.at("HOTA"), m.at("IDF1"));
      } else {
        std::snprintf(buf, sizeof buf, " %.4f (HOTA %.3f, IDF1 %.3f) |", m.at("EAO_oUID"), m.at("HOTA"),
                      m.at("IDF1"));
      }
      out += buf;
    }
    out += "\n";
  }
  return out;
}

}  // namespace skytrack::experiment
