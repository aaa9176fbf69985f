// skytrack sweep FAMILY.yaml (--samples N | --grid | --search PARAM) --out DIR [--jobs J] ...:
// expand a scenario family into a plan, run every sample on J worker processes (this program's
// own `sweep-task`), merge the scores; or find breaking points by bisection.
// skytrack sweep-task DIR --index K: run one sample of a written plan (a worker; a Slurm task).
// skytrack sweep-merge DIR: merge whatever results DIR holds.
#include <filesystem>
#include <iostream>
#include <limits>

#include "app/commands.h"
#include "app/tracker_setup.h"
#include "cluster/slurm.h"
#include "core/error.h"
#include "experiment/family.h"
#include "experiment/regress.h"
#include "experiment/search.h"
#include "experiment/sweep.h"

namespace skytrack::app {
namespace {

namespace fs = std::filesystem;

struct SweepArgs {
  std::string family;
  std::string out;
  long long samples = 0;
  bool grid = false;
  std::string search;
  std::string target = "IDSW<=0";
  int search_seeds = 3;
  std::string floors;  // --floors FILE (with --search)
  int jobs = 1;
  std::vector<std::string> trackers;
  long long seed = -1;
  int width = 0, height = 0, frames = 0;
  TrackerSetupArgs setup;
  bool keep_images = false;
  bool plan_only = false;
  bool quiet = false;
  std::string bin_metric = "IDF1";
  bool target_given = false, search_seeds_given = false;
  // --slurm: the samples as a Slurm job array and a dependent merge job.
  bool slurm = false;
  cluster::SlurmOptions slurm_options;
  bool jobs_given = false, slurm_only_given = false;
};

// This program, for the worker processes.
std::string SelfPath() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this program (/proc/self/exe): " + ec.message());
  return self.string();
}

experiment::WorkerCommand TaskCommand(const std::string& dir) {
  const std::string self = SelfPath();
  return [self, dir](size_t index) {
    return std::vector<std::string>{self, "sweep-task", dir, "--index", std::to_string(index), "--quiet"};
  };
}

// --slurm: task i of the array runs sample i (only the samples without an ok result), then the
// merge job runs once the array ended, whatever its tasks' exit status (afterany).
void SubmitSweep(const SweepArgs& a, const std::string& dir, const experiment::Plan& plan,
                 const std::vector<size_t>& todo) {
  const std::vector<std::string> active = a.slurm_options.dry_run ? std::vector<std::string>{}
                                                                  : cluster::ActiveJobs(dir);
  if (!active.empty()) {
    std::string ids;
    for (const std::string& id : active) ids += (ids.empty() ? "" : ", ") + id;
    throw InputError("skytrack sweep --slurm",
                     "jobs " + ids + " of the last submission (" + dir +
                         "/slurm/jobs.json) are still queued or running; wait for them or scancel them");
  }
  if (todo.empty()) {
    std::cout << "sweep: all " << plan.entries.size()
              << " samples have a result; nothing to submit (merge: skytrack sweep-merge " << dir << ")\n";
    return;
  }
  const std::string self = SelfPath();
  cluster::ArrayJob job;
  job.name = "skytrack-sweep-" + plan.family;
  job.dir = dir;
  job.shard_command = {self, "sweep-task", dir, "--index", cluster::kShardToken, "--quiet"};
  job.failure_command = {self, "sweep-task", dir, "--index", cluster::kShardToken, "--record-failure"};
  job.merge_command = {self, "sweep-merge", dir, "--bin-metric", a.bin_metric};
  job.shards = todo;
  cluster::Submission s;
  try {
    s = cluster::SubmitArray(job, a.slurm_options);
  } catch (const cluster::SlurmError& e) {
    throw CLI::RuntimeError(std::string("sweep --slurm: ") + e.what(), 1);
  }
  std::cout << "sweep: " << plan.entries.size() << " samples, " << plan.entries.size() - todo.size()
            << " already done, " << todo.size() << " to run as array tasks " << s.array_spec << '\n';
  if (a.slurm_options.dry_run) {
    std::cout << "wrote " << s.array_script << " and " << s.merge_script << "; submit with:\n";
    for (const std::string& c : s.commands) std::cout << "  " << c << '\n';
    return;
  }
  std::cout << "submitted array job " << s.array_job_id << " and merge job " << s.merge_job_id
            << " (afterany); logs in " << dir << "/slurm/logs, the merged table in "
            << (fs::path(dir) / experiment::kSummaryFile).string() << '\n';
}

void SweepCommand(const SweepArgs& a) {
  const int modes = (a.samples > 0 ? 1 : 0) + (a.grid ? 1 : 0) + (a.search.empty() ? 0 : 1);
  if (modes != 1)
    throw InputError("skytrack sweep", "give exactly one of --samples N, --grid and --search PARAM");
  // Options that belong to another mode are refused rather than ignored.
  if (a.search.empty() && (a.target_given || a.search_seeds_given || !a.floors.empty()))
    throw InputError("skytrack sweep", "--target, --search-seeds and --floors are for --search");
  if (!a.slurm && a.slurm_only_given)
    throw InputError("skytrack sweep", "--partition, --array-parallel, --sbatch-option and "
                                       "--dry-run are for --slurm");
  if (a.slurm && (!a.search.empty() || a.plan_only || a.jobs_given))
    throw InputError("skytrack sweep", "--slurm submits a --samples or --grid sweep as a job array; "
                                       "it does not take --search, --plan-only or --jobs");
  const experiment::Target target = experiment::ParseTarget(a.target);
  if (a.grid && a.seed >= 0)
    throw InputError("skytrack sweep", "--seed seeds the draws of --samples (and the first seed of "
                                       "--search); a --grid has no draws");

  const experiment::Family family = experiment::LoadFamily(a.family);
  experiment::SampleRunSettings cl;
  cl.trackers = a.trackers;
  if (a.width > 0) cl.width_px = a.width;
  if (a.height > 0) cl.height_px = a.height;
  if (a.frames > 0) cl.frames = a.frames;
  cl.tracker_setup = ToTrackerSetup(a.setup);
  // Workers (and Slurm tasks) may start elsewhere: the models directory as an absolute path.
  if (!cl.tracker_setup.models_dir.empty())
    cl.tracker_setup.models_dir = fs::absolute(cl.tracker_setup.models_dir).lexically_normal().string();
  cl.keep_images = a.keep_images;
  const experiment::SampleRunSettings run =
      experiment::ResolveRunSettings(family, cl, a.width > 0, a.height > 0);

  const std::string dir = fs::absolute(a.out).lexically_normal().string();
  experiment::WorkerOptions workers;
  workers.jobs = a.jobs;
  workers.quiet = a.quiet;

  if (!a.search.empty()) {
    if (a.plan_only)
      throw InputError("skytrack sweep", "--plan-only is for --samples and --grid (a search plans "
                                         "each round from the last one's results)");
    experiment::SearchOptions so;
    so.parameter = a.search;
    so.target = target;
    so.seeds = a.search_seeds;
    if (a.seed >= 0) so.first_seed = static_cast<uint64_t>(a.seed);
    // The floors are read before anything runs: a bad file is found at once.
    nlohmann::json floors;
    if (!a.floors.empty()) {
      floors = experiment::ReadFloors(a.floors);
      if (!floors.contains("breaking_points") || !floors["breaking_points"].contains(family.name))
        throw InputError(SourceLocation{a.floors, 0, 0}, "breaking_points." + family.name, "",
                         "no floors for this family (add breaking_points." + family.name + ")");
    }
    const nlohmann::json s = experiment::RunSearch(family, run, so, dir, TaskCommand(dir), workers);
    const experiment::Plan plan = experiment::ReadPlan(dir);
    experiment::WriteMerge(dir, plan, experiment::MergeSweep(dir, plan));
    experiment::PrintSearch(std::cout, s);
    std::cout << "wrote " << (fs::path(dir) / experiment::kSearchFile).string() << '\n';
    if (!floors.is_null()) {
      const std::vector<std::string> failures = experiment::CheckBreakingPointFloors(s, floors, a.floors);
      for (const std::string& f : failures) std::cerr << "sweep: breaking point: " << f << '\n';
      if (!failures.empty())
        throw CLI::RuntimeError("sweep: " + std::to_string(failures.size()) +
                                    " breaking point(s) below their floor",
                                1);
      std::cout << "sweep: every breaking point at or above its floor (" << a.floors << ")\n";
    }
    return;
  }

  experiment::ExpandOptions eo;
  eo.mode = a.grid ? experiment::ExpandOptions::Mode::kGrid : experiment::ExpandOptions::Mode::kSamples;
  eo.samples = static_cast<size_t>(a.samples);
  eo.seed = a.seed >= 0 ? static_cast<uint64_t>(a.seed) : 1;
  const experiment::Plan plan = experiment::ExpandPlan(family, run, eo);
  experiment::WritePlan(dir, plan);
  if (a.plan_only) {
    std::cout << "wrote " << (fs::path(dir) / experiment::kPlanFile).string() << ": "
              << plan.entries.size() << " samples\n";
    return;
  }
  const std::vector<size_t> todo = experiment::SamplesToRun(dir, plan);
  if (a.slurm) {
    SubmitSweep(a, dir, plan, todo);
    return;
  }
  if (!a.quiet)
    std::cerr << "sweep: " << plan.entries.size() << " samples, " << plan.entries.size() - todo.size()
              << " already done, running " << todo.size() << " on " << std::max(1, a.jobs)
              << (a.jobs > 1 ? " workers\n" : " worker\n");
  experiment::RunWorkers(dir, plan, todo, TaskCommand(dir), workers);
  const nlohmann::json summary = experiment::MergeSweep(dir, plan);
  experiment::WriteMerge(dir, plan, summary);
  experiment::PrintSummary(std::cout, summary, a.bin_metric);
  std::cout << "wrote " << (fs::path(dir) / experiment::kSummaryFile).string() << '\n';
  const size_t failed = summary["failed"].size() + summary["missing"].size();
  if (failed > 0)
    throw CLI::RuntimeError("sweep: " + std::to_string(failed) + " of " +
                                std::to_string(plan.entries.size()) +
                                " samples failed (their errors are in summary.json)",
                            1);
}

struct TaskArgs {
  std::string dir;
  long long index = -1;
  bool quiet = false;
  std::string record_failure;
};

struct MergeArgs {
  std::string dir;
  std::string bin_metric = "IDF1";
};

}  // namespace

void AddSweepCommand(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sweep", "Run a scenario family (docs/sweeps.md): --samples N seeded draws or the --grid of "
               "its parameters, each sample simulated, tracked with each configuration and scored "
               "on --jobs worker processes, merged into DIR/summary.json (mean and spread per "
               "configuration and parameter bin); or --search PARAM for the value where a "
               "configuration stops meeting --target. Resumes: samples with a result are skipped");
  cmd->add_option("family", a->family, "Family YAML file (base scenario + varied parameters)")->required();
  cmd->add_option("--out", a->out, "Sweep folder (plan.json, samples/K/, summary.json, ...)")->required();
  cmd->add_option("--samples", a->samples, "Draw N samples (seeded by --seed, default 1)")
      ->check(IntegerIn(1, 1000000));
  cmd->add_flag("--grid", a->grid, "Every combination of the parameters' values");
  cmd->add_option("--search", a->search, "Find the breaking point over this parameter (its name)");
  cmd->add_option("--target", a->target,
                  "With --search: METRIC OP NUMBER a configuration must meet, on the mean over the "
                  "seeds (default IDSW<=0: no identity switch on any seed)")
      ->capture_default_str();
  cmd->add_option("--search-seeds", a->search_seeds, "With --search: seeds per probe (default 3)")
      ->check(IntegerIn(1, 1000));
  cmd->add_option("--floors", a->floors,
                  "With --search: floors file (tests/scenarios/floors.json); exit 1 when a "
                  "configuration meets the target only up to a value below its floor "
                  "(breaking_points.FAMILY)");
  cmd->add_option("--jobs", a->jobs, "Worker processes at once (default 1)")->check(IntegerIn(1, 256));
  cmd->add_option("--trackers", a->trackers,
                  "Comma-separated configurations (default: the family's run.trackers, else all)")
      ->delimiter(',');
  cmd->add_option("--seed", a->seed, "--samples: seed of the draws (default 1); --search: the first "
                                     "scenario seed (default the base scenario's)")
      ->check(IntegerIn(0, std::numeric_limits<long long>::max()));
  cmd->add_option("--width", a->width, "Image width of every sample (default: the family's, else 640)")
      ->check(IntegerIn(16, 8192));
  cmd->add_option("--height", a->height, "Image height of every sample (default: the family's, else 360)")
      ->check(IntegerIn(16, 8192));
  cmd->add_option("--frames", a->frames, "Simulate only the first N frames of every sample")
      ->check(IntegerIn(1, 1000000));
  AddTrackerSetupOptions(cmd, &a->setup,
                         "for every sample, as skytrack run: applies to every configuration that "
                         "has the part; each part must be in one");
  cmd->add_flag("--keep-images", a->keep_images, "Keep each sample's frame images (default: removed)");
  cmd->add_flag("--plan-only", a->plan_only, "Write DIR/plan.json and stop (run samples with sweep-task)");
  cmd->add_option("--bin-metric", a->bin_metric, "Metric of the per-bin tables (default IDF1)");
  cmd->add_flag("--quiet", a->quiet, "No progress on stderr");
  cmd->add_flag("--slurm", a->slurm,
                "Submit the samples without a result as a Slurm job array (task i runs sample i) "
                "and a merge job after it (docs/cluster.md); DIR must be on a shared file system");
  cmd->add_option("--partition", a->slurm_options.partition, "With --slurm: the partition");
  cmd->add_option("--array-parallel", a->slurm_options.array_parallel,
                  "With --slurm: at most K array tasks at once (default: no limit)")
      ->check(IntegerIn(1, 100000));
  cmd->add_option("--sbatch-option", a->slurm_options.sbatch_options,
                  "With --slurm: an extra sbatch option for both jobs (e.g. --time=02:00:00); repeatable")
      ->allow_extra_args(false);
  cmd->add_flag("--dry-run", a->slurm_options.dry_run,
                "With --slurm: write the plan and the sbatch scripts, print the sbatch commands, submit nothing");
  cmd->callback([a, cmd] {
    a->jobs_given = cmd->get_option("--jobs")->count() > 0;
    a->slurm_only_given = cmd->get_option("--partition")->count() > 0 ||
                          cmd->get_option("--array-parallel")->count() > 0 ||
                          cmd->get_option("--sbatch-option")->count() > 0 ||
                          cmd->get_option("--dry-run")->count() > 0;
    a->target_given = cmd->get_option("--target")->count() > 0;
    a->search_seeds_given = cmd->get_option("--search-seeds")->count() > 0;
    SweepCommand(*a);
  });

  auto t = std::make_shared<TaskArgs>();
  CLI::App* task = app.add_subcommand(
      "sweep-task", "Run sample K of the plan in DIR (what sweep's workers run; one Slurm array "
                    "task): writes DIR/samples/K/result.json whole; exit 1 when the sample failed "
                    "(its error is in the result)");
  task->add_option("dir", t->dir, "Sweep folder holding plan.json")->required();
  task->add_option("--index", t->index, "Sample index K (0-based)")
      ->required()
      ->check(IntegerIn(0, 100000000));
  task->add_flag("--quiet", t->quiet, "Print nothing (the result file says everything)");
  task->add_option("--record-failure", t->record_failure,
                   "Do not run: record sample K as failed with this error unless it has a result "
                   "(what a stopped Slurm task runs)");
  task->callback([t, task] {
    if (task->get_option("--record-failure")->count() > 0) {
      const bool wrote = experiment::RecordSampleFailure(t->dir, static_cast<size_t>(t->index), t->record_failure);
      if (!t->quiet)
        std::cout << (wrote ? "recorded sample " : "kept the result of sample ") << t->index << '\n';
      return;
    }
    const bool ok = experiment::RunSampleTask(t->dir, static_cast<size_t>(t->index));
    if (!ok) {
      const experiment::Plan plan = experiment::ReadPlan(t->dir);
      nlohmann::json r;
      experiment::ReadSampleResult(t->dir, plan.entries.at(static_cast<size_t>(t->index)), &r);
      throw CLI::RuntimeError("sweep-task: sample " + std::to_string(t->index) + " failed: " +
                                  (r.contains("error") ? r["error"].get<std::string>() : ""),
                              1);
    }
    if (!t->quiet)
      std::cout << "wrote " << (fs::path(t->dir) / "samples" / std::to_string(t->index) / experiment::kResultFile).string()
                << '\n';
  });

  auto m = std::make_shared<MergeArgs>();
  CLI::App* merge = app.add_subcommand(
      "sweep-merge", "Merge the results in DIR into summary.json, summary.csv and samples.csv and "
                     "print the table; missing and failed samples are listed (exit 1 if any)");
  merge->add_option("dir", m->dir, "Sweep folder holding plan.json")->required();
  merge->add_option("--bin-metric", m->bin_metric, "Metric of the per-bin tables (default IDF1)");
  merge->callback([m] {
    const experiment::Plan plan = experiment::ReadPlan(m->dir);
    const nlohmann::json summary = experiment::MergeSweep(m->dir, plan);
    experiment::WriteMerge(m->dir, plan, summary);
    experiment::PrintSummary(std::cout, summary, m->bin_metric);
    std::cout << "wrote " << (fs::path(m->dir) / experiment::kSummaryFile).string() << '\n';
    const size_t bad = summary["failed"].size() + summary["missing"].size();
    if (bad > 0)
      throw CLI::RuntimeError("sweep-merge: " + std::to_string(bad) + " of " +
                                  std::to_string(plan.entries.size()) + " samples failed or missing",
                              1);
  });
}

}  // namespace skytrack::app
