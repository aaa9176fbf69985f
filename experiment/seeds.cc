#include "experiment/seeds.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <ostream>
#include <set>

#include "core/error.h"
#include "core/file_io.h"
#include "core/ranges.h"
#include "eval/evaluate.h"
#include "experiment/regress.h"

namespace skytrack::experiment {
namespace {

namespace fs = std::filesystem;

// One seed or range item; throws the rule it breaks.
uint64_t ParseSeedNumber(const std::string& item, const std::string& field, const std::string& text) {
  const std::string rule = "seeds are comma-separated integers in [0, 2^63 - 1] or ranges A-B "
                           "with A <= B (e.g. 1-10 or 1,3,5)";
  if (item.empty() || item.size() > 19 ||
      !std::all_of(item.begin(), item.end(), [](char c) { return c >= '0' && c <= '9'; }))
    throw InputError(SourceLocation{}, field, text, rule + "; not a seed: '" + item + "'");
  const unsigned long long v = std::stoull(item);
  if (v > static_cast<unsigned long long>(std::numeric_limits<long long>::max()))
    throw InputError(SourceLocation{}, field, text, rule + "; out of range: " + item);
  return v;
}

}  // namespace

std::vector<uint64_t> ParseSeeds(const std::string& text, const std::string& field) {
  std::vector<uint64_t> seeds;
  std::set<uint64_t> seen;
  if (text.empty())
    throw InputError(SourceLocation{}, field, text, "an empty seed list (e.g. 1-10 or 1,3,5)");
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const size_t dash = item.find('-');
    uint64_t lo, hi;
    if (dash == std::string::npos) {
      lo = hi = ParseSeedNumber(item, field, text);
    } else {
      lo = ParseSeedNumber(item.substr(0, dash), field, text);
      hi = ParseSeedNumber(item.substr(dash + 1), field, text);
      if (hi < lo)
        throw InputError(SourceLocation{}, field, text, "range '" + item + "': A-B needs A <= B");
    }
    if (hi - lo >= kMaxSeeds || seeds.size() + (hi - lo + 1) > kMaxSeeds)
      throw InputError(SourceLocation{}, field, text,
                       "at most " + std::to_string(kMaxSeeds) + " seeds in all");
    for (uint64_t s = lo;; ++s) {
      if (!seen.insert(s).second)
        throw InputError(SourceLocation{}, field, text, "seed " + std::to_string(s) + " given twice");
      seeds.push_back(s);
      if (s == hi) break;
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return seeds;
}

std::string SeedsToString(const std::vector<uint64_t>& seeds) { return FormatRuns(seeds); }

double StudentT975(int df) {
  static const double kTable[30] = {12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646,
                                    2.3060,  2.2622, 2.2281, 2.2010, 2.1788, 2.1604, 2.1448,
                                    2.1314,  2.1199, 2.1098, 2.1009, 2.0930, 2.0860, 2.0796,
                                    2.0739,  2.0687, 2.0639, 2.0595, 2.0555, 2.0518, 2.0484,
                                    2.0452,  2.0423};
  if (df < 1) return std::numeric_limits<double>::quiet_NaN();
  if (df <= 30) return kTable[df - 1];
  // Beyond the table t is close to linear in 1 / df.
  static const double kDf[5] = {30, 40, 60, 120, std::numeric_limits<double>::infinity()};
  static const double kT[5] = {2.0423, 2.0211, 2.0003, 1.9799, 1.95996};
  const double x = 1.0 / df;
  for (int i = 0; i < 4; ++i) {
    const double x0 = 1.0 / kDf[i], x1 = 1.0 / kDf[i + 1];  // 1 / inf = 0
    if (x <= x0 && x >= x1) return kT[i + 1] + (kT[i] - kT[i + 1]) * (x - x1) / (x0 - x1);
  }
  return kT[4];
}

SeedStats Summarise(const std::vector<double>& values) {
  SeedStats s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) return s;
  double sum = 0;
  s.min = s.max = values.front();
  for (double v : values) {
    sum += v;
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
  }
  s.mean = sum / s.n;
  if (s.n > 1) {
    double ss = 0;
    for (double v : values) ss += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(ss / (s.n - 1));
    s.ci95 = StudentT975(s.n - 1) * s.sd / std::sqrt(static_cast<double>(s.n));
  }
  return s;
}

const std::vector<std::string>& SeedMetrics() {
  static const std::vector<std::string> kMetrics = [] {
    std::vector<std::string> m = RegressionMetrics();
    m.push_back("IDSW");
    m.push_back(kClosedLoopMetric);
    return m;
  }();
  return kMetrics;
}

void CollectSeedValues(SeedRunReport* report) {
  report->values.clear();
  report->configurations.clear();
  for (const RunReport& run : report->runs) {
    for (const ConfigurationResult& r : run.results) {
      if (!report->values.count(r.configuration)) report->configurations.push_back(r.configuration);
      const nlohmann::json m = eval::MetricsToJson(r.metrics);
      auto& per_metric = report->values[r.configuration];
      for (const std::string& k : SeedMetrics()) {
        if (k == kClosedLoopMetric) {
          if (r.closed_loop) per_metric[k].push_back(r.closed_loop->time_on_target);
        } else {
          per_metric[k].push_back(m.at(k).get<double>());
        }
      }
    }
  }
}

SeedRunReport RunSeeds(const scenario::Scenario& scenario, const RunOptions& options,
                       const std::vector<uint64_t>& seeds, const std::string& out_dir) {
  if (seeds.empty()) throw InputError("skytrack run", "--seeds: no seeds");
  if (options.seed)
    throw InputError(SourceLocation{}, "--seed", std::to_string(*options.seed),
                     "give either --seed or --seeds, not both");
  const fs::path out(out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError(out_dir, "cannot create output folder: " + ec.message());
  // A previous run's manifest goes first: the folder is visibly incomplete until this one ends.
  RemoveFileIfPresent((out / kRunManifest).string());
  for (const char* f : {"scores.json", "timings.json"}) RemoveFileIfPresent((out / f).string());

  SeedRunReport report;
  report.seeds = seeds;
  for (uint64_t seed : seeds) {
    RunOptions o = options;
    o.seed = seed;
    report.runs.push_back(RunScenario(scenario, o, (out / "seeds" / std::to_string(seed)).string()));
  }
  const RunReport& first = report.runs.front();
  report.scenario_name = first.scenario_name;
  report.frames = first.frames;
  report.width_px = first.width_px;
  report.height_px = first.height_px;
  CollectSeedValues(&report);

  WriteFileAtomically((out / "scores.json").string(), SeedScoresToJson(report).dump(2) + "\n");
  nlohmann::json timings = nlohmann::json::object();
  for (const std::string& c : report.configurations) {
    std::vector<double> fps;
    for (const RunReport& run : report.runs)
      for (const ConfigurationResult& r : run.results)
        if (r.configuration == c) fps.push_back(r.tracking_fps);
    timings[c] = {{"tracking_fps", SeedStatsToJson(Summarise(fps), fps)}};
  }
  WriteFileAtomically((out / "timings.json").string(), timings.dump(2) + "\n");

  nlohmann::json manifest;
  manifest["complete"] = true;
  manifest["kind"] = "seeds";
  manifest["scenario"] = report.scenario_name;
  manifest["seeds"] = seeds;
  manifest["frames"] = report.frames;
  manifest["width_px"] = report.width_px;
  manifest["height_px"] = report.height_px;
  manifest["configurations"] = report.configurations;
  manifest["tracker_setup"] = TrackerSetupToJson(options.tracker_setup);
  nlohmann::json runs = nlohmann::json::array();
  for (uint64_t seed : seeds) runs.push_back("seeds/" + std::to_string(seed));
  manifest["runs"] = runs;
  manifest["files"] = {"scores.json", "timings.json"};
  WriteFileAtomically((out / kRunManifest).string(), manifest.dump(2) + "\n");
  return report;
}

nlohmann::json SeedStatsToJson(const SeedStats& s, const std::vector<double>& values) {
  return {{"mean", s.mean}, {"ci95", s.ci95}, {"sd", s.sd}, {"min", s.min}, {"max", s.max},
          {"values", values}};
}

nlohmann::json SeedScoresToJson(const SeedRunReport& report) {
  nlohmann::json j;
  j["scenario"] = report.scenario_name;
  j["frames"] = report.frames;
  j["width_px"] = report.width_px;
  j["height_px"] = report.height_px;
  j["seeds"] = report.seeds;
  nlohmann::json configs = nlohmann::json::object();
  for (const std::string& c : report.configurations) {
    nlohmann::json m = nlohmann::json::object();
    for (const auto& [metric, values] : report.values.at(c))
      if (!values.empty()) m[metric] = SeedStatsToJson(Summarise(values), values);
    configs[c] = m;
  }
  j["configurations"] = configs;
  return j;
}

void PrintSeedTable(std::ostream& out, const SeedRunReport& report) {
  size_t w = 13;
  for (const std::string& c : report.configurations) w = std::max(w, c.size());
  char buf[512];
  out << "scenario " << report.scenario_name << ": " << report.frames << " frames at "
      << report.width_px << "x" << report.height_px << ", seeds " << SeedsToString(report.seeds)
      << " (" << report.seeds.size() << "): mean +- 95 % interval of the mean\n";
  const bool loop = !report.runs.empty() && report.runs.front().oracle.has_value();
  std::snprintf(buf, sizeof buf, "%-*s %15s %15s %15s %15s %15s %13s%s\n", static_cast<int>(w),
                "configuration", "EAO oUID", "EAO aUID", "HOTA", "IDF1", "MOTA", "IDSW",
                loop ? "       on target" : "");
  out << buf;
  const auto cell = [](const std::vector<double>& v, const char* fmt) {
    const SeedStats s = Summarise(v);
    char c[64];
    std::snprintf(c, sizeof c, fmt, s.mean, s.ci95);
    return std::string(c);
  };
  for (const std::string& c : report.configurations) {
    const auto& v = report.values.at(c);
    std::string line;
    std::snprintf(buf, sizeof buf, "%-*s", static_cast<int>(w), c.c_str());
    line += buf;
    for (const char* k : {"EAO_oUID", "EAO_aUID", "HOTA", "IDF1", "MOTA"}) {
      std::snprintf(buf, sizeof buf, " %15s", cell(v.at(k), "%.3f +- %.3f").c_str());
      line += buf;
    }
    std::snprintf(buf, sizeof buf, " %13s", cell(v.at("IDSW"), "%.1f +- %.1f").c_str());
    line += buf;
    if (loop && v.count(kClosedLoopMetric)) {
      std::snprintf(buf, sizeof buf, " %15s", cell(v.at(kClosedLoopMetric), "%.3f +- %.3f").c_str());
      line += buf;
    }
    out << line << '\n';
  }
}

}  // namespace skytrack::experiment
