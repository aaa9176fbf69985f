#pragma once
// One sample of a sweep as a task (`skytrack sweep-task`): DIR/samples/K/run (as `skytrack run`
// writes it) and DIR/samples/K/result.json, written whole when the sample ends; a result counts
// only when its index and key match the plan entry's.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/plan.h"

namespace skytrack::experiment {

inline constexpr const char* kResultFile = "result.json";

// DIR/samples/K: the folder of sample K.
std::filesystem::path SampleDir(const std::string& dir, size_t index);

enum class SampleState { kMissing, kOk, kFailed };

// The state of sample `entry` in DIR: kOk / kFailed from a readable result.json whose index and
// key match the entry; kMissing for no file, a file that is not complete JSON of that layout (a
// half-written or corrupt one), or a result of another plan (key mismatch). *result gets the
// parsed file when not missing.
SampleState ReadSampleResult(const std::string& dir, const PlanEntry& entry,
                             nlohmann::json* result = nullptr);

// Runs sample `index` of the plan in DIR (the `skytrack sweep-task` command): simulate, track,
// score into DIR/samples/K/run, then writes DIR/samples/K/result.json. A failure of the sample
// (any exception while it runs) is written as a failed result and returned as false; a bad DIR or
// index throws InputError.
bool RunSampleTask(const std::string& dir, size_t index);

// Records sample `index` of the plan in DIR as failed with `error` (a worker that was stopped:
// `skytrack sweep-task --record-failure`, run by a Slurm task's SIGTERM trap), unless the sample
// already has a valid result (ok or failed), which is kept. Returns true when it wrote one.
bool RecordSampleFailure(const std::string& dir, size_t index, const std::string& error);

// Writes DIR/samples/K/result.json as failed with `error` (a worker that ended without a result).
void WriteFailedResult(const std::string& dir, const Plan& plan, const PlanEntry& entry,
                       const std::string& error);

// The samples of the plan that have no ok result yet (missing, half-written, failed, stale).
std::vector<size_t> SamplesToRun(const std::string& dir, const Plan& plan);

}  // namespace skytrack::experiment
