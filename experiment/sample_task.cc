// One sample as a task: run it, or record it failed; read its result.
#include "experiment/sample_task.h"

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/file_io.h"
#include "experiment/experiment.h"
#include "scenario/load.h"

namespace skytrack::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// --index must name a sample of the plan.
void CheckSampleIndex(const std::string& dir, const Plan& plan, size_t index) {
  if (index >= plan.entries.size())
    throw InputError(SourceLocation{"--index", 0, 0}, "", std::to_string(index),
                     "must be below " + std::to_string(plan.entries.size()) +
                         " (the number of samples in " + (fs::path(dir) / kPlanFile).string() + ")");
}

}  // namespace

fs::path SampleDir(const std::string& dir, size_t index) {
  return fs::path(dir) / "samples" / std::to_string(index);
}

void WriteFailedResult(const std::string& dir, const Plan& plan, const PlanEntry& e,
                       const std::string& error) {
  json r = {{"index", e.index}, {"key", e.key}, {"status", "failed"}, {"error", error},
            {"parameters", ValuesJson(plan, e)}, {"seed", e.seed}};
  fs::create_directories(SampleDir(dir, e.index));
  WriteFileAtomically((SampleDir(dir, e.index) / kResultFile).string(), r.dump(2) + "\n");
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
    o.tracker_setup = plan.run.tracker_setup;
    o.quiet = true;
    const RunReport report = RunScenario(s, o, (sample_dir / "run").string());
    if (!plan.run.keep_images) {
      fs::remove_all(sample_dir / "run" / "sequence" / "img1", ec);
      // A closed-loop sample (gimbal mode track): each configuration's own sequence.
      for (const ConfigurationResult& c : report.results)
        if (c.closed_loop) fs::remove_all(fs::path(c.sequence_dir) / "img1", ec);
    }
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

}  // namespace skytrack::experiment
