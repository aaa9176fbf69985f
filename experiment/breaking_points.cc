// The breaking-point search over real samples: rounds of probes, bisection per configuration.
#include "experiment/breaking_points.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <set>

#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "experiment/merge.h"
#include "experiment/sample_task.h"

namespace skytrack::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string RangeText(const Parameter& p) {
  const Domain& d = p.domain;
  if (!d.is_range) {
    std::string s;
    for (double c : d.choices) s += (s.empty() ? "" : ", ") + FormatValue(c);
    return "{" + s + "}";
  }
  return "[" + FormatValue(d.min) + ", " + FormatValue(d.max) + "]";
}

std::string Num(double v) { return FormatNumber(v); }

}  // namespace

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

std::optional<double> HeldUpTo(const json& r) {
  const std::string outcome = r.value("outcome", "");
  if (outcome == "boundary" && r.value("passes", "") == "below") return r["last_pass"].get<double>();
  if (outcome != "meets_everywhere") return std::nullopt;
  double top = -std::numeric_limits<double>::infinity();
  for (const json& p : r["probes"]) top = std::max(top, p["value"].get<double>());
  return top;
}

std::vector<std::string> CheckBreakingPointFloors(const json& search, const json& floors,
                                                  const std::string& file) {
  const std::string family = search.at("family").get<std::string>();
  if (!floors.contains("breaking_points") || !floors["breaking_points"].contains(family))
    throw InputError(SourceLocation{file, 0, 0}, "breaking_points." + family, "",
                     "no floors for this family (add breaking_points." + family + ")");
  const json& f = floors["breaking_points"][family];
  for (const char* key : {"parameter", "target"})
    if (f[key] != search.at(key))
      throw InputError(SourceLocation{file, 0, 0}, "breaking_points." + family + "." + key,
                       f[key].get<std::string>(),
                       "the search ran with " + std::string(key) + " " + search.at(key).get<std::string>() +
                           ": floors hold for the same search only");
  std::vector<std::string> failures;
  char buf[256];
  for (const auto& [config, floor] : f["configurations"].items()) {
    if (!search["configurations"].contains(config)) {
      failures.push_back(config + ": has a floor in " + file + " but was not searched");
      continue;
    }
    const std::optional<double> held = HeldUpTo(search["configurations"][config]);
    if (held && *held >= floor.get<double>()) continue;
    std::snprintf(buf, sizeof buf, "%s: meets %s up to %s, below its floor %s (%s)", config.c_str(),
                  search["target"].get<std::string>().c_str(),
                  held ? Num(*held).c_str() : "nowhere", Num(floor.get<double>()).c_str(), file.c_str());
    failures.push_back(buf);
  }
  return failures;
}

}  // namespace skytrack::experiment
