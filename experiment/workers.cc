// Local worker processes for a sweep's samples (posix_spawn, waitpid).
#include "experiment/workers.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <stdexcept>

#include "core/progress.h"
#include "experiment/sample_task.h"

extern char** environ;

namespace skytrack::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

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

}  // namespace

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

}  // namespace skytrack::experiment
