#include "experiment/experiment.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/error.h"
#include "core/mot_io.h"
#include "eval/evaluate.h"
#include "scenario/load.h"
#include "sim/pipeline/simulator.h"
#include "tracker/configurations.h"

namespace skytrack::experiment {
namespace {

namespace fs = std::filesystem;

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path.string(), "cannot open file for writing");
  out << text;
  if (!out) throw InputError(path.string(), "write failed");
}

std::vector<std::string> RequestedTrackers(const RunOptions& options) {
  const std::vector<std::string> known = tracker::ListConfigurations();
  if (options.trackers.empty()) return known;
  for (const std::string& name : options.trackers) {
    bool found = false;
    for (const std::string& k : known) found = found || k == name;
    if (!found) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InputError(SourceLocation{}, "--trackers", name,
                       "unknown tracker configuration; valid names: " + list);
    }
  }
  return options.trackers;
}

// Value of a regression metric from the evaluation JSON of one configuration.
double MetricValue(const nlohmann::json& metrics, const std::string& name) {
  return metrics.at(name).get<double>();
}

}  // namespace

RunReport RunScenario(const scenario::Scenario& scenario, const RunOptions& options,
                      const std::string& out_dir) {
  const std::vector<std::string> trackers = RequestedTrackers(options);
  tracker::TrackerSetup setup;
  for (const std::string& s : options.tracker_settings)
    setup.settings.push_back(tracker::ParseOptionSetting(s, SourceLocation{"--set", 0, 0}));
  setup.models_dir = options.models_dir;
  setup.skip_absent_parts = true;
  tracker::CheckTrackerSetup(trackers, setup);  // before anything runs
  const bool progress = !options.quiet && isatty(fileno(stderr));

  sim::SimulateOptions sim_options;
  sim_options.seed = options.seed;
  sim_options.frames = options.frames;
  sim_options.width_px = options.width_px;
  sim_options.height_px = options.height_px;
  if (progress)
    sim_options.progress = [](int f, int n) {
      std::fprintf(stderr, "\rsimulate: frame %d/%d", f, n);
      if (f == n) std::fprintf(stderr, "\n");
    };
  const scenario::Scenario resolved = sim::ApplyOverrides(scenario, sim_options);

  const fs::path out(out_dir);
  std::error_code ec;
  fs::create_directories(out / "tracks", ec);
  if (ec) throw InputError(out_dir, "cannot create output folder: " + ec.message());
  const fs::path seq = out / "sequence";
  const sim::SimulateSummary summary = sim::SimulateToDirectory(scenario, sim_options, seq.string());
  WriteText(out / "scenario.resolved.yaml", scenario::EmitScenario(resolved));

  RunReport report;
  report.scenario_name = resolved.name;
  report.sequence_dir = seq.string();
  report.frames = summary.frames;
  report.width_px = resolved.image.width_px;
  report.height_px = resolved.image.height_px;

  const std::vector<GroundTruthBox> gt = ReadGroundTruth((seq / "gt" / "gt.txt").string());
  for (const std::string& name : trackers) {
    std::function<void(int, int)> tick;
    if (progress)
      tick = [&name](int f, int n) {
        if (f == n || f % 10 == 0) std::fprintf(stderr, "\rtrack %s: frame %d/%d", name.c_str(), f, n);
        if (f == n) std::fprintf(stderr, "\n");
      };
    const tracker::TrackerRun run = tracker::RunTracker(name, seq.string(), tick, setup);
    ConfigurationResult r;
    r.configuration = name;
    r.tracks_file = (out / "tracks" / (name + ".txt")).string();
    WriteTracks(r.tracks_file, run.tracks);
    eval::SequenceInput in;
    in.name = name;
    in.gt = gt;
    in.tracks = run.tracks;
    in.gt_source = (seq / "gt" / "gt.txt").string();
    in.tracks_source = r.tracks_file;
    r.metrics = eval::EvaluateSequence(in);
    r.tracking_fps = run.tracking_fps();
    r.total_fps = run.total_fps();
    report.results.push_back(std::move(r));
  }

  WriteText(out / "scores.json", ScoresToJson(report).dump(2) + "\n");
  nlohmann::json timings;
  for (const auto& r : report.results)
    timings[r.configuration] = {{"tracking_fps", r.tracking_fps}, {"total_fps", r.total_fps}};
  WriteText(out / "timings.json", timings.dump(2) + "\n");
  return report;
}

void PrintScoreTable(std::ostream& out, const RunReport& report) {
  size_t w = 13;
  for (const auto& r : report.results) w = std::max(w, r.configuration.size());
  char buf[256];
  out << "scenario " << report.scenario_name << ": " << report.frames << " frames at "
      << report.width_px << "x" << report.height_px << "\n";
  std::snprintf(buf, sizeof buf, "%-*s %9s %9s %7s %7s %7s %5s %10s\n", static_cast<int>(w),
                "configuration", "EAO oUID", "EAO aUID", "HOTA", "IDF1", "MOTA", "IDSW", "frames/s");
  out << buf;
  for (const auto& r : report.results) {
    const auto& m = r.metrics;
    std::snprintf(buf, sizeof buf, "%-*s %9.4f %9.4f %7.3f %7.3f %7.3f %5ld %10.1f\n",
                  static_cast<int>(w), r.configuration.c_str(), m.eao.eao_ouid, m.eao.eao_auid,
                  m.hota.HOTA(), m.identity.idf1, m.clear.mota, m.clear.idsw, r.tracking_fps);
    out << buf;
  }
}

nlohmann::json ScoresToJson(const RunReport& report) {
  nlohmann::json j;
  j["scenario"] = report.scenario_name;
  j["frames"] = report.frames;
  j["width_px"] = report.width_px;
  j["height_px"] = report.height_px;
  nlohmann::json configs = nlohmann::json::object();
  for (const auto& r : report.results) configs[r.configuration] = eval::MetricsToJson(r.metrics);
  j["configurations"] = configs;
  return j;
}

const std::vector<std::string>& RegressionMetrics() {
  static const std::vector<std::string> kMetrics = {"EAO_oUID", "EAO_aUID", "HOTA", "IDF1", "MOTA"};
  return kMetrics;
}

nlohmann::json BaselineEntry(const RunReport& report) {
  nlohmann::json entry = nlohmann::json::object();
  for (const auto& r : report.results) {
    const nlohmann::json m = eval::MetricsToJson(r.metrics);
    nlohmann::json e = nlohmann::json::object();
    for (const std::string& k : RegressionMetrics()) e[k] = MetricValue(m, k);
    entry[r.configuration] = e;
  }
  return entry;
}

std::vector<RegressionFailure> CompareToBaseline(const RunReport& report,
                                                 const nlohmann::json& baseline) {
  std::vector<RegressionFailure> failures;
  const double margin = baseline.at("margin").get<double>();
  const auto& scenarios = baseline.at("scenarios");
  for (const auto& r : report.results) {
    const nlohmann::json m = eval::MetricsToJson(r.metrics);
    for (const std::string& k : RegressionMetrics()) {
      RegressionFailure f{report.scenario_name, r.configuration, k, 0, MetricValue(m, k), ""};
      if (!scenarios.contains(report.scenario_name) ||
          !scenarios[report.scenario_name].contains(r.configuration) ||
          !scenarios[report.scenario_name][r.configuration].contains(k)) {
        f.message = "no baseline value (rewrite the baseline with skytrack regress --update)";
        failures.push_back(f);
        continue;
      }
      f.baseline = scenarios[report.scenario_name][r.configuration][k].get<double>();
      if (!(f.measured >= f.baseline - margin)) {
        char buf[256];
        std::snprintf(buf, sizeof buf, "%.4f is more than %.4f below the baseline %.4f", f.measured,
                      margin, f.baseline);
        f.message = buf;
        failures.push_back(f);
      }
    }
  }
  return failures;
}

}  // namespace skytrack::experiment
