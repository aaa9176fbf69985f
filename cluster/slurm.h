#pragma once
// Slurm job arrays for sharded work (docs/cluster.md). A shard is one index of the work (a sweep
// sample, a range of dataset sequences) that a command runs on its own and writes atomically to
// the output folder on a shared file system; a merge command then reads whatever shards exist.
// SubmitArray writes, into DIR/slurm/:
//   array.sbatch   the job array: task i runs the shard command with i in place of kShardToken;
//                  on SIGTERM (scancel, time limit) it runs the failure command, if any, so the
//                  shard is recorded as failed rather than left half-done
//   merge.sbatch   the merge command, submitted with --dependency=afterany:<array job id>
//   logs/task-I.out, logs/merge.out   the jobs' output (written by Slurm)
//   jobs.json      what was submitted: array and merge job ids, the shard list, the commands
// and submits both with `sbatch --parsable` (or, dry run, only prints the commands).
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace skytrack::cluster {

// Stands for the array task's index ($SLURM_ARRAY_TASK_ID) in a command's arguments.
inline constexpr const char* kShardToken = "{shard}";
inline constexpr const char* kSlurmFolder = "slurm";
inline constexpr const char* kJobsFile = "jobs.json";

// sbatch failed or answered without a job id (Slurm down, no sbatch, a bad partition): the
// message holds the command and its output. Not bad input of skytrack's, not a bug.
class SlurmError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SlurmOptions {
  std::string partition;              // "" the cluster's default partition
  int array_parallel = 0;             // at most this many tasks at once ("%K"); 0 no limit
  std::vector<std::string> sbatch_options;  // extra "#SBATCH" lines, e.g. "--time=01:00:00"
  bool dry_run = false;               // write the scripts, print the commands, submit nothing
  std::string sbatch = "sbatch";      // the program (tests may point it elsewhere)
};

struct ArrayJob {
  std::string name;                   // job name; the merge job gets name + "-merge"
  std::string dir;                    // the output folder (absolute; shared by every node)
  std::vector<std::string> shard_command;    // argv, kShardToken where the index goes
  std::vector<std::string> failure_command;  // argv + the reason appended; empty: none
  std::vector<std::string> merge_command;    // argv
  std::vector<size_t> shards;         // the indices to run (sorted, unique, non-empty)
  int cpus_per_task = 1;
};

struct Submission {
  std::string array_script, merge_script;    // paths
  std::string array_spec;                    // the --array= value
  std::vector<std::string> commands;         // the sbatch command lines (shell-quoted)
  std::string array_job_id, merge_job_id;    // "" on a dry run
};

// "0-3,7,9-11" (+ "%K" when parallel > 0): the indices as Slurm's --array list.
std::string ArraySpec(const std::vector<size_t>& indices, int parallel);
// The argument quoted for a POSIX shell ('...' with ' escaped).
std::string ShellQuote(const std::string& word);
// The options' own checks ("FIELD: VALUE: RULE" into *error).
bool IsValid(const SlurmOptions& options, std::string* error);

// Writes the scripts and submits (see the file comment). Throws SlurmError when sbatch
// fails (its output in the message) and InputError for options that fail IsValid.
Submission SubmitArray(const ArrayJob& job, const SlurmOptions& options);

// The job ids of DIR/slurm/jobs.json that Slurm still has queued or running (squeue), so a
// re-submission does not run a shard twice. Empty when there is no jobs.json or squeue is absent.
std::vector<std::string> ActiveJobs(const std::string& dir);

}  // namespace skytrack::cluster
