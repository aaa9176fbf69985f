#include "cluster/slurm.h"

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_io.h"

namespace skytrack::cluster {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// Runs a shell command line; its stdout and stderr together into *output. Returns the exit
// status (-1 when it could not start or was killed).
int RunCapture(const std::string& command, std::string* output) {
  output->clear();
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) output->append(buf, n);
  const int status = pclose(p);
  if (status == -1 || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

// A command's argv as a shell line; kShardToken becomes "$SLURM_ARRAY_TASK_ID".
std::string CommandLine(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& a : argv) {
    if (!line.empty()) line += ' ';
    line += a == kShardToken ? std::string("\"$SLURM_ARRAY_TASK_ID\"") : ShellQuote(a);
  }
  return line;
}

std::string Header(const std::string& name, const std::string& output, const SlurmOptions& o,
                   int cpus) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "#SBATCH --job-name=" << name << '\n'
    << "#SBATCH --output=" << output << '\n'
    << "#SBATCH --cpus-per-task=" << cpus << '\n';
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << '\n';
  for (const std::string& opt : o.sbatch_options) s << "#SBATCH " << opt << '\n';
  return s.str();
}

// sbatch --parsable prints "ID" or "ID;CLUSTER".
std::string JobId(const std::string& out, const std::string& command) {
  std::string line = out;
  const size_t nl = line.find_last_not_of("\r\n");
  line = nl == std::string::npos ? "" : line.substr(0, nl + 1);
  const size_t last = line.rfind('\n');
  if (last != std::string::npos) line = line.substr(last + 1);
  line = line.substr(0, line.find(';'));
  if (line.empty() || line.find_first_not_of("0123456789") != std::string::npos)
    throw SlurmError("sbatch gave no job id: " + command + ": " + out);
  return line;
}

std::string Submit(const std::string& command) {
  std::string out;
  const int rc = RunCapture(command, &out);
  if (rc != 0)
    throw SlurmError("sbatch failed (exit " + std::to_string(rc) + "): " + command + ": " + out);
  return JobId(out, command);
}

}  // namespace

std::string ArraySpec(const std::vector<size_t>& indices, int parallel) {
  std::string spec;
  for (size_t i = 0; i < indices.size();) {
    size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (!spec.empty()) spec += ',';
    spec += std::to_string(indices[i]);
    if (j > i) spec += '-' + std::to_string(indices[j]);
    i = j + 1;
  }
  if (parallel > 0) spec += '%' + std::to_string(parallel);
  return spec;
}

std::string ShellQuote(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789_-./=:,+@%") == std::string::npos)
    return word;
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

bool IsValid(const SlurmOptions& o, std::string* error) {
  if (o.array_parallel < 0) {
    *error = "--array-parallel: " + std::to_string(o.array_parallel) + ": must be 0 (no limit) or more";
    return false;
  }
  for (const std::string& opt : o.sbatch_options)
    if (opt.rfind("--", 0) != 0 || opt.find('\n') != std::string::npos) {
      *error = "--sbatch-option: " + opt + ": must be one sbatch option starting with --";
      return false;
    }
  if (o.partition.find_first_of(" \t\n'\"") != std::string::npos) {
    *error = "--partition: " + o.partition + ": must be a partition name (no spaces or quotes)";
    return false;
  }
  return true;
}

Submission SubmitArray(const ArrayJob& job, const SlurmOptions& o) {
  std::string error;
  if (!IsValid(o, &error)) throw InputError("--slurm", error);
  if (job.shards.empty()) throw std::logic_error("SubmitArray: no shards to run");
  const fs::path slurm = fs::path(job.dir) / kSlurmFolder;
  std::error_code ec;
  fs::create_directories(slurm / "logs", ec);
  if (ec) throw InputError(slurm.string(), "cannot create the folder: " + ec.message());

  Submission s;
  s.array_script = (slurm / "array.sbatch").string();
  s.merge_script = (slurm / "merge.sbatch").string();
  s.array_spec = ArraySpec(job.shards, o.array_parallel);

  // The array: the shard command in the background so that SIGTERM (scancel, time limit)
  // reaches the trap at once; the trap stops the shard and records it as failed.
  std::ostringstream a;
  a << Header(job.name, (slurm / "logs" / "task-%a.out").string(), o, job.cpus_per_task)
    << "# Generated by skytrack: array task I runs shard I of " << job.dir << ".\n"
    << "# Submitted as: sbatch --array=LIST " << ShellQuote(s.array_script) << "\n"
    << "set -u\n"
    << "child=\n"
    << "on_term() {\n"
    << "  [ -n \"$child\" ] && kill -TERM \"$child\" 2>/dev/null; wait \"$child\" 2>/dev/null\n";
  if (!job.failure_command.empty())
    a << "  " << CommandLine(job.failure_command)
      << " 'the Slurm task was stopped by SIGTERM (scancel or its time limit)'\n";
  a << "  exit 143\n"
    << "}\n"
    << "trap on_term TERM\n"
    << CommandLine(job.shard_command) << " &\n"
    << "child=$!\n"
    << "wait \"$child\"\n";
  WriteFileAtomically(s.array_script, a.str());

  std::ostringstream m;
  m << Header(job.name + "-merge", (slurm / "logs" / "merge.out").string(), o, 1)
    << "# Generated by skytrack: merges the shards of " << job.dir << " once the array ended.\n"
    << "exec " << CommandLine(job.merge_command) << '\n';
  WriteFileAtomically(s.merge_script, m.str());

  const std::string array_cmd = ShellQuote(o.sbatch) + " --parsable --array=" + s.array_spec + " " +
                                ShellQuote(s.array_script);
  if (o.dry_run) {
    s.commands = {array_cmd, ShellQuote(o.sbatch) + " --parsable --dependency=afterany:<array job id> " +
                                 ShellQuote(s.merge_script)};
    return s;
  }
  s.array_job_id = Submit(array_cmd);
  const std::string merge_cmd = ShellQuote(o.sbatch) + " --parsable --dependency=afterany:" +
                                s.array_job_id + " " + ShellQuote(s.merge_script);
  s.commands = {array_cmd, merge_cmd};
  s.merge_job_id = Submit(merge_cmd);

  const json jobs = {{"array_job_id", s.array_job_id}, {"merge_job_id", s.merge_job_id},
                     {"array", s.array_spec}, {"shards", job.shards}, {"commands", s.commands}};
  WriteFileAtomically((slurm / kJobsFile).string(), jobs.dump(2) + "\n");
  return s;
}

std::vector<std::string> ActiveJobs(const std::string& dir) {
  const fs::path file = fs::path(dir) / kSlurmFolder / kJobsFile;
  std::error_code ec;
  if (!fs::exists(file, ec)) return {};
  CheckInputFileType(file.string());  // a FIFO there must not block the submission
  json j;
  try {
    std::ifstream in(file);
    j = json::parse(std::string(std::istreambuf_iterator<char>(in), {}));
  } catch (const std::exception&) {
    return {};
  }
  std::vector<std::string> active;
  for (const char* key : {"array_job_id", "merge_job_id"}) {
    if (!j.contains(key) || !j[key].is_string()) continue;
    const std::string id = j[key];
    std::string out;
    if (RunCapture("squeue -h -o %i -j " + ShellQuote(id), &out) == 0 &&
        out.find_first_not_of(" \r\n") != std::string::npos)
      active.push_back(id);
  }
  return active;
}

}  // namespace skytrack::cluster
