// The merge: statistics over the ok samples, per configuration and per parameter bin; CSV files.
#include "experiment/merge.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "experiment/sample_task.h"

namespace skytrack::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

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

}  // namespace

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

}  // namespace skytrack::experiment
