#pragma once
// Running a sweep's samples on local worker processes (each `skytrack sweep-task DIR --index K`),
// at most J at once, each with its log in DIR/samples/K/log.txt.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "experiment/plan.h"

namespace skytrack::experiment {

// The command line of the worker that runs sample K (argv; argv[0] the program).
using WorkerCommand = std::function<std::vector<std::string>(size_t index)>;

struct WorkerOptions {
  int jobs = 1;                  // worker processes at once
  bool quiet = false;            // no progress on stderr
  std::string progress_label = "sweep";
};

// Runs the samples `indices` of `plan` (already written to DIR), at most `jobs` at once, each
// as the process `command(K)` with stdout and stderr into DIR/samples/K/log.txt. A worker that
// ends without a valid result (killed, crashed) gets a failed result written for it. Each failed
// sample is reported on stderr ("sweep: sample K (a=1, b=2): failed: ERROR") and the others go
// on. Returns the number of failed samples among `indices`.
size_t RunWorkers(const std::string& dir, const Plan& plan, const std::vector<size_t>& indices,
                  const WorkerCommand& command, const WorkerOptions& options);

}  // namespace skytrack::experiment
