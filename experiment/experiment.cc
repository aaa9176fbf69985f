#include "experiment/experiment.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/error.h"
#include "core/progress.h"
#include "core/file_io.h"
#include "core/mot_io.h"
#include "eval/classes.h"
#include "eval/evaluate.h"
#include "eval/scorecard.h"
#include "scenario/load.h"
#include "sim/pipeline/simulator.h"
#include "tracker/configurations.h"

namespace skytrack::experiment {
namespace {

namespace fs = std::filesystem;

void WriteText(const fs::path& path, const std::string& text) {
  WriteFileAtomically(path.string(), text);
}

// The files a previous run's manifest lists (relative paths inside the run folder only); empty
// when there is no readable manifest.
std::vector<std::string> PreviousRunFiles(const fs::path& manifest) {
  std::vector<std::string> files;
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec)) return files;
  std::ifstream in(manifest);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("files") || !j["files"].is_array()) return files;
  for (const auto& f : j["files"]) {
    if (!f.is_string()) continue;
    const fs::path p = fs::path(f.get<std::string>()).lexically_normal();
    if (p.empty() || p.is_absolute() || *p.begin() == "..") continue;
    files.push_back(p.string());
  }
  return files;
}

// Clears what an earlier run left in `out`: the manifest first (so an interrupted rerun is
// visibly incomplete), then the files it listed and the result files this run will write.
// The sequence folder is cleared by the simulator itself.
void RemovePreviousRun(const fs::path& out, const std::vector<std::string>& trackers) {
  const std::vector<std::string> listed = PreviousRunFiles(out / kRunManifest);
  RemoveFileIfPresent((out / kRunManifest).string());
  for (const std::string& f : listed)
    if (f.rfind("sequence/", 0) != 0) RemoveFileIfPresent((out / f).string());
  for (const char* f : {"scores.json", "timings.json"}) RemoveFileIfPresent((out / f).string());
  for (const std::string& name : trackers)
    RemoveFileIfPresent((out / "tracks" / (name + ".txt")).string());
}

std::vector<std::string> RequestedTrackers(const RunOptions& options) {
  const std::vector<std::string> known = tracker::ListConfigurations();
  if (options.trackers.empty()) return tracker::InPaperOrder(known);  // the paper's rows first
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

}  // namespace

nlohmann::json TrackerSetupToJson(const tracker::TrackerSetup& setup) {
  nlohmann::json settings = nlohmann::json::array();
  for (const tracker::OptionSetting& s : setup.settings)
    settings.push_back({{"key", s.key}, {"value", s.value}, {"file", s.where.file},
                        {"line", s.where.line}, {"column", s.where.column}});
  return {{"settings", settings}, {"models_dir", setup.models_dir}};
}

RunReport RunScenario(const scenario::Scenario& scenario, const RunOptions& options,
                      const std::string& out_dir) {
  const std::vector<std::string> trackers = RequestedTrackers(options);
  std::string scorecard_error;
  if (!options.scorecard.IsValid(&scorecard_error))
    throw InputError("skytrack run", "scorecard options: " + scorecard_error);
  tracker::TrackerSetup setup = options.tracker_setup;
  setup.skip_absent_parts = true;
  tracker::CheckTrackerSetup(trackers, setup);  // before anything runs
  const ProgressStyle style = ProgressStyleFor(options.quiet);

  sim::pipeline::SimulateOptions sim_options;
  sim_options.seed = options.seed;
  sim_options.frames = options.frames;
  sim_options.width_px = options.width_px;
  sim_options.height_px = options.height_px;
  auto sim_progress = std::make_shared<Progress>("simulate", "frames", style);
  sim_options.progress = [sim_progress](int f, int n) { sim_progress->Update(f, n); };
  const scenario::Scenario resolved = sim::pipeline::ApplyOverrides(scenario, sim_options);

  const fs::path out(out_dir);
  std::error_code ec;
  fs::create_directories(out / "tracks", ec);
  if (ec) throw InputError(out_dir, "cannot create output folder: " + ec.message());
  RemovePreviousRun(out, trackers);
  const bool closed_loop = resolved.gimbal.mode == scenario::GimbalMode::kTrack;
  RunReport report;
  report.scenario_name = resolved.name;
  report.width_px = resolved.image.width_px;
  report.height_px = resolved.image.height_px;
  report.frames = resolved.frame_count;
  const fs::path seq = out / "sequence";
  const auto score = [&](ConfigurationResult& r, const std::vector<TrackBox>& tracks,
                         const fs::path& sequence) {
    const std::vector<GroundTruthBox> gt = ReadGroundTruth((sequence / "gt" / "gt.txt").string());
    const std::vector<EventRecord> events = ReadEvents((sequence / "events.csv").string());
    r.tracks_file = (out / "tracks" / (r.configuration + ".txt")).string();
    WriteTracks(r.tracks_file, tracks);
    eval::SequenceInput in;
    in.name = r.configuration;
    in.gt = gt;
    in.tracks = tracks;
    in.gt_source = (sequence / "gt" / "gt.txt").string();
    in.tracks_source = r.tracks_file;
    r.metrics = eval::EvaluateSequence(in);
    r.per_class = eval::EvaluateClasses(in);
    r.scorecard = eval::ComputeScorecard(in, events, options.scorecard);
  };
  if (closed_loop) {
    for (const std::string& name : trackers) {
      Progress loop_progress("closed loop " + name, "frames", style);
      std::function<void(int, int)> tick = [&loop_progress](int f, int n) { loop_progress.Update(f, n); };
      const ClosedLoopRun run = RunClosedLoop(resolved, name, setup,
                                              (out / "closed_loop" / name).string(), tick);
      ConfigurationResult r;
      r.configuration = name;
      r.sequence_dir = run.sequence_dir;
      score(r, run.tracks, run.sequence_dir);
      r.closed_loop = run.metrics;
      r.tracking_fps = run.track_s > 0 ? run.frames / run.track_s : 0;
      const double all_s = run.simulate_s + run.encode_s + run.track_s + run.control_s;
      r.total_fps = all_s > 0 ? run.frames / all_s : 0;
      r.closed_loop_frame_ms = run.frames > 0 ? 1000.0 * all_s / run.frames : 0;
      report.results.push_back(std::move(r));
    }
    Progress oracle_progress("closed loop oracle", "frames", style);
    std::function<void(int, int)> tick = [&oracle_progress](int f, int n) { oracle_progress.Update(f, n); };
    report.oracle = RunClosedLoop(resolved, kOracle, setup, (out / "closed_loop" / kOracle).string(), tick).metrics;
    report.sequence_dir = (out / "closed_loop" / kOracle / "sequence").string();
  } else {
    const sim::pipeline::SimulateSummary summary =
        sim::pipeline::SimulateResolvedToDirectory(resolved, sim_options, seq.string());
    report.sequence_dir = seq.string();
    report.frames = summary.frames;
    for (const std::string& name : trackers) {
      Progress track_progress("track " + name, "frames", style);
      std::function<void(int, int)> tick = [&track_progress](int f, int n) { track_progress.Update(f, n); };
      const tracker::TrackerRun run = tracker::RunTracker(name, seq.string(), tick, setup);
      ConfigurationResult r;
      r.configuration = name;
      r.sequence_dir = seq.string();
      score(r, run.tracks, seq);
      r.tracking_fps = run.tracking_fps();
      r.total_fps = run.total_fps();
      report.results.push_back(std::move(r));
    }
  }

  WriteText(out / "scores.json", ScoresToJson(report).dump(2) + "\n");
  nlohmann::json timings;
  for (const auto& r : report.results)
  {
    timings[r.configuration] = {{"tracking_fps", r.tracking_fps}, {"total_fps", r.total_fps}};
    if (r.closed_loop) timings[r.configuration]["closed_loop_frame_ms"] = r.closed_loop_frame_ms;
  }
  WriteText(out / "timings.json", timings.dump(2) + "\n");

  // Last: the manifest that marks the folder as one complete run.
  nlohmann::json manifest;
  manifest["complete"] = true;
  manifest["scenario"] = resolved.name;
  manifest["seed"] = resolved.seed;
  manifest["frames"] = report.frames;
  manifest["width_px"] = report.width_px;
  manifest["height_px"] = report.height_px;
  manifest["configurations"] = trackers;
  manifest["tracker_setup"] = TrackerSetupToJson(options.tracker_setup);
  manifest["closed_loop"] = closed_loop;
  std::vector<std::string> files;
  std::vector<std::string> sequences;
  if (closed_loop) {
    for (const std::string& name : trackers) sequences.push_back("closed_loop/" + name);
    sequences.push_back(std::string("closed_loop/") + kOracle);
  } else {
    sequences.push_back(".");
  }
  for (const std::string& base : sequences) {
    const std::string p = base == "." ? "sequence/" : base + "/sequence/";
    for (const char* f : {"seqinfo.ini", "gt/gt.txt", "det/det.txt", "metadata.csv",
                          "metadata.klv", "events.csv", "scenario.resolved.yaml"})
      files.push_back(p + f);
    if (base != ".") {
      files.push_back(base + "/commands.csv");
      files.push_back(base + "/designation.json");
    }
  }
  for (const std::string& name : trackers) files.push_back("tracks/" + name + ".txt");
  for (const char* f : {"scores.json", "timings.json"}) files.push_back(f);
  manifest["files"] = files;
  WriteText(out / kRunManifest, manifest.dump(2) + "\n");
  return report;
}

void PrintScoreTable(std::ostream& out, const RunReport& report) {
  size_t w = 13;
  for (const auto& r : report.results) {
    w = std::max(w, r.configuration.size());
    for (const auto& c : r.per_class.classes) w = std::max(w, c.class_name.size() + 2);
  }
  char buf[256];
  out << "scenario " << report.scenario_name << ": " << report.frames << " frames at "
      << report.width_px << "x" << report.height_px << "\n";
  std::snprintf(buf, sizeof buf, "%-*s %9s %9s %7s %7s %7s %5s %10s\n", static_cast<int>(w),
                "configuration", "EAO oUID", "EAO aUID", "HOTA", "IDF1", "MOTA", "IDSW", "frames/s");
  out << buf;
  const auto row = [&](const std::string& name, const eval::SequenceMetrics& m, const char* fps) {
    std::snprintf(buf, sizeof buf, "%-*s %9.4f %9.4f %7.3f %7.3f %7.3f %5ld %10s\n",
                  static_cast<int>(w), name.c_str(), m.eao.eao_ouid, m.eao.eao_auid, m.hota.HOTA(),
                  m.identity.idf1, m.clear.mota, m.clear.idsw, fps);
    out << buf;
  };
  for (const auto& r : report.results) {
    char fps[32];
    std::snprintf(fps, sizeof fps, "%.1f", r.tracking_fps);
    row(r.configuration, r.metrics, fps);
    // Each class on its own (gt class against the tracks' class), indented under the row.
    for (const auto& c : r.per_class.classes) row("  " + c.class_name, c.metrics, "");
  }
  // Closed loop (docs/closed_loop.md "Metrics"): per configuration, then the oracle.
  if (report.oracle) {
    out << "closed loop: designated target (from its designation on; oracle = the same controller "
           "on the true box)\n";
    std::snprintf(buf, sizeof buf, "%-*s %9s %9s %9s %8s %6s %9s %9s %10s\n", static_cast<int>(w),
                  "configuration", "on target", "on track", "centre px", "centre %", "losses",
                  "relock s", "height px", "ms/frame");
    out << buf;
    const auto loop_row = [&](const std::string& name, const ClosedLoopMetrics& m, double ms) {
      char relock[32] = "-", frame_ms[32] = "-";
      if (m.relock_time_s) std::snprintf(relock, sizeof relock, "%.1f", *m.relock_time_s);
      if (ms > 0) std::snprintf(frame_ms, sizeof frame_ms, "%.1f", ms);
      std::snprintf(buf, sizeof buf, "%-*s %9.3f %9.3f %9.1f %8.1f %6d %9s %9.1f %10s\n",
                    static_cast<int>(w), name.c_str(), m.time_on_target, m.track_on_target,
                    m.centring_error_px, m.centring_error_pct, m.lock_losses, relock,
                    m.target_height_px, frame_ms);
      out << buf;
    };
    for (const auto& r : report.results)
      if (r.closed_loop) loop_row(r.configuration, *r.closed_loop, r.closed_loop_frame_ms);
    loop_row(kOracle, *report.oracle, 0);
  }
  // Identity kept across the events (docs/metrics.md "Per-event scorecard"): kept / judged.
  std::vector<EventKind> kinds;
  for (const auto& r : report.results)
    for (const auto& [kind, counts] : r.scorecard.by_kind)
      if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) kinds.push_back(kind);
  if (kinds.empty()) return;
  std::sort(kinds.begin(), kinds.end());
  out << "identity kept across events (kept/judged per kind, eval scorecard)\n";
  std::snprintf(buf, sizeof buf, "%-*s", static_cast<int>(w), "configuration");
  out << buf;
  for (EventKind k : kinds) {
    std::snprintf(buf, sizeof buf, " %13s", ToString(k));
    out << buf;
  }
  out << '\n';
  for (const auto& r : report.results) {
    std::snprintf(buf, sizeof buf, "%-*s", static_cast<int>(w), r.configuration.c_str());
    out << buf;
    for (EventKind k : kinds) {
      std::string cell = "-";
      for (const auto& [kind, c] : r.scorecard.by_kind)
        if (kind == k && c.Judged() > 0) cell = std::to_string(c.kept) + "/" + std::to_string(c.Judged());
      std::snprintf(buf, sizeof buf, " %13s", cell.c_str());
      out << buf;
    }
    out << '\n';
  }
}

nlohmann::json ScoresToJson(const RunReport& report) {
  nlohmann::json j;
  j["scenario"] = report.scenario_name;
  j["frames"] = report.frames;
  j["width_px"] = report.width_px;
  j["height_px"] = report.height_px;
  nlohmann::json configs = nlohmann::json::object();
  for (const auto& r : report.results) {
    nlohmann::json m = eval::MetricsToJson(r.metrics);
    m["per_class"] = eval::PerClassToJson(r.per_class);
    m["scorecard"] = eval::ScorecardToJson(r.scorecard);
    if (r.closed_loop) m["closed_loop"] = ClosedLoopToJson(*r.closed_loop);
    configs[r.configuration] = m;
  }
  j["configurations"] = configs;
  if (report.oracle) j["oracle"] = {{"closed_loop", ClosedLoopToJson(*report.oracle)}};
  return j;
}

}  // namespace skytrack::experiment
