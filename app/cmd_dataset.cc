// skytrack dataset reid: the simulated re-identification dataset in the Market-1501 layout.
// skytrack dataset tracklets: the DeepEKF training sequences (docs/tracklets.md).
#include <cstdio>
#include <iostream>
#include <memory>

#include <filesystem>

#include "app/commands.h"
#include "cluster/slurm.h"
#include "core/error.h"
#include "core/progress.h"
#include "learn/reid_dataset.h"
#include "learn/sequence_chips.h"
#include "learn/tracklets.h"

#ifndef SKYTRACK_SCENES_DIR
#define SKYTRACK_SCENES_DIR "scenes"
#endif

namespace skytrack::app {
namespace {

namespace fs = std::filesystem;

std::string SelfPath() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this program (/proc/self/exe): " + ec.message());
  return self.string();
}

// The merge's report: the manifest, or the sequences still missing with their shards.
void PrintTrackletMerge(const learn::TrackletPlan& plan, const learn::TrackletMergeResult& m) {
  const learn::TrackletDatasetSummary& s = m.summary;
  if (m.written) {
    std::cout << "wrote " << (fs::path(plan.options.out_dir) / "manifest.json").string() << ": "
              << s.sequences << " sequences (" << s.train_sequences << " train, "
              << s.validation_sequences << " validation, " << s.test_sequences << " test), "
              << s.entity_frames << " entity-frames (" << s.detected_entity_frames << " detected), "
              << s.detections << " detections\n";
    return;
  }
  for (int i : m.missing) {
    const int shard = i / plan.shard_size;
    std::cout << "missing: sequence " << i << " (shard " << shard << "): no complete record; see "
              << (fs::path(plan.options.out_dir) / cluster::kSlurmFolder / "logs" /
                  ("task-" + std::to_string(shard) + ".out")).string()
              << " if it ran on Slurm\n";
  }
  throw CLI::RuntimeError("dataset tracklets-merge: " + std::to_string(m.missing.size()) + " of " +
                              std::to_string(plan.options.sequences) +
                              " sequences missing; no manifest.json written (re-submit to run "
                              "their shards)",
                          1);
}

struct TrackletSlurmArgs {
  bool slurm = false, plan_only = false;
  int shard_size = 0;  // 0: ceil(sequences / 1000)
  cluster::SlurmOptions options;
};

void SubmitTracklets(const learn::TrackletDatasetOptions& o, const TrackletSlurmArgs& a) {
  const int shard_size = a.shard_size > 0 ? a.shard_size : std::max(1, (o.sequences + 999) / 1000);
  const learn::TrackletPlan plan = learn::MakeTrackletPlan(o, shard_size);
  const std::string dir = plan.options.out_dir;
  // A plan of other options would make the existing records stale; the records' keys say so.
  learn::WriteTrackletPlan(plan);
  if (a.plan_only) {
    std::cout << "wrote " << (fs::path(dir) / learn::kTrackletPlanFile).string() << ": "
              << o.sequences << " sequences in " << plan.shards() << " shards of " << shard_size << '\n';
    return;
  }
  const std::vector<std::string> active = a.options.dry_run ? std::vector<std::string>{}
                                                            : cluster::ActiveJobs(dir);
  if (!active.empty())
    throw InputError("skytrack dataset tracklets --slurm",
                     "job " + active.front() + " of the last submission (" + dir +
                         "/slurm/jobs.json) is still queued or running; wait for it or scancel it");
  const std::vector<size_t> shards = learn::TrackletShardsToRun(plan);
  if (shards.empty()) {
    // Writing the plan removed the manifest: the merge (here, it is quick) writes it again.
    std::cout << "dataset: every sequence is complete; nothing to submit\n";
    PrintTrackletMerge(plan, learn::MergeTrackletDataset(plan));
    return;
  }
  const std::string self = SelfPath();
  cluster::ArrayJob job;
  job.name = "skytrack-tracklets";
  job.dir = dir;
  job.shard_command = {self, "dataset", "tracklets-task", dir, "--index", cluster::kShardToken};
  job.merge_command = {self, "dataset", "tracklets-merge", dir};
  job.shards = shards;
  cluster::Submission s;
  try {
    s = cluster::SubmitArray(job, a.options);
  } catch (const cluster::SlurmError& e) {
    throw CLI::RuntimeError(std::string("dataset tracklets --slurm: ") + e.what(), 1);
  }
  std::cout << "dataset: " << o.sequences << " sequences in " << plan.shards() << " shards of "
            << shard_size << ", " << shards.size() << " to run as array tasks " << s.array_spec << '\n';
  if (a.options.dry_run) {
    std::cout << "wrote " << s.array_script << " and " << s.merge_script << "; submit with:\n";
    for (const std::string& c : s.commands) std::cout << "  " << c << '\n';
    return;
  }
  std::cout << "submitted array job " << s.array_job_id << " and merge job " << s.merge_job_id
            << " (afterany); logs in " << dir << "/slurm/logs\n";
}

}  // namespace

void AddDatasetCommand(CLI::App& app) {
  CLI::App* dataset = app.add_subcommand("dataset", "Generate training data for learned comparators");
  dataset->require_subcommand(1);
  auto o = std::make_shared<learn::ReidDatasetOptions>();
  o->assets_dir = SKYTRACK_SCENES_DIR;
  CLI::App* reid = dataset->add_subcommand(
      "reid",
      "Render randomized people and vehicles seen by several cameras, cut their truth boxes with "
      "the tracker's chip cutter (100x100) and write the Market-1501 layout (bounding_box_train/, "
      "bounding_box_test/, query/, PPPP_cCsS_FFFFFF_DD.jpg) and manifest.json. The same options "
      "give identical files.");
  reid->add_option("--out", o->out_dir, "dataset folder (created if needed)")->required();
  reid->add_option("--identities", o->identities, "number of identities, train + test")
      ->capture_default_str();
  reid->add_option("--seed", o->seed, "random seed")->capture_default_str();
  reid->add_option("--cameras", o->cameras, "cameras per scene (2-9)")->capture_default_str();
  reid->add_option("--group-size", o->group_size, "identities per scene")->capture_default_str();
  reid->add_option("--frames", o->frames, "frames per camera (1 Hz)")->capture_default_str();
  reid->add_option("--chips-per-camera", o->chips_per_camera,
                   "chips kept per identity and camera")->capture_default_str();
  reid->add_option("--width", o->width_px, "rendered frame width")->capture_default_str();
  reid->add_option("--height", o->height_px, "rendered frame height")->capture_default_str();
  reid->add_option("--lookalike-fraction", o->lookalike_fraction,
                   "share of identities in look-alike pairs (near-identical clothing)")
      ->capture_default_str();
  reid->add_option("--vehicle-fraction", o->vehicle_fraction, "share of cars and trucks")
      ->capture_default_str();
  reid->add_option("--looks", o->looks,
                   "rich (garments from neutrals and hues, sleeves, backpacks, hair, shoes) or "
                   "basic (the first datasets' looks)")
      ->capture_default_str();
  reid->add_option("--camera-draw", o->camera_draw,
                   "scenarios (person heights as the shipped and edge scenarios show them, a "
                   "quarter of the cameras with a strong light change and colour cast) or "
                   "log-uniform (10-60 px, the datasets before)")
      ->capture_default_str();
  reid->add_option("--lookalikes", o->lookalikes,
                   "apart (the two of a look-alike pair in different scenes) or same-scene")
      ->capture_default_str();
  reid->add_option("--assets", o->assets_dir, "folder of the meshes")->capture_default_str();
  auto quiet = std::make_shared<bool>(false);
  reid->add_flag("--quiet", *quiet, "No progress on stderr (default: a bar on a terminal, a line "
                                    "per tenth otherwise)");
  reid->callback([o, quiet] {
    Progress bar("dataset", "sequences", ProgressStyleFor(*quiet));
    const learn::ReidDatasetSummary s =
        learn::GenerateReidDataset(*o, [&bar](int k, int n) { bar.Update(k, n); });
    std::cout << "wrote " << o->out_dir << ": " << s.train_identities << " train identities ("
              << s.train_chips << " chips), " << s.test_identities << " test identities ("
              << s.query_chips << " query, " << s.gallery_chips << " gallery chips), "
              << s.dropped_test_identities << " test identities dropped (< 2 cameras), "
              << s.sequences << " sequences, people " << s.chip_height_min_px << "-"
              << s.chip_height_max_px << " px tall\n";
  });

  auto sc = std::make_shared<learn::SequenceChipsOptions>();
  CLI::App* from_seq = dataset->add_subcommand(
      "reid-from-sequences",
      "Cut a re-identification test set from MOTChallenge sequences (e.g. simulated scenarios): "
      "each sequence split in time into --cameras parts (cameras), the truth boxes of people "
      "(with --vehicles all classes) at least --min-height px tall cut with the tracker's chip "
      "cutter, per identity and part the middle chip a query and the others the gallery; writes "
      "the Market-1501 layout, frame_colour.csv and manifest.json for skytrack eval-reid.");
  from_seq->add_option("sequences", sc->sequences, "sequence folders (gt/gt.txt, images)")->required();
  from_seq->add_option("--out", sc->out_dir, "dataset folder (created if needed)")->required();
  from_seq->add_option("--cameras", sc->cameras, "parts per sequence (2-9)")->capture_default_str();
  from_seq->add_option("--chips-per-camera", sc->chips_per_camera, "chips kept per identity and part")
      ->capture_default_str();
  from_seq->add_option("--min-height", sc->min_height_px, "smallest box height, px")->capture_default_str();
  from_seq->add_option("--min-visibility", sc->min_visibility, "smallest truth visibility")
      ->capture_default_str();
  from_seq->add_flag("--vehicles", sc->vehicles, "also the vehicles (every class, not only people)");
  from_seq->callback([sc] {
    const learn::SequenceChipsSummary s = learn::CutSequenceChips(*sc);
    std::cout << "wrote " << sc->out_dir << ": " << s.identities << " identities (" << s.query_chips
              << " query, " << s.gallery_chips << " gallery chips), " << s.dropped_identities
              << " dropped (seen in < 2 parts)\n";
  });

  auto t = std::make_shared<learn::TrackletDatasetOptions>();
  t->assets_dir = SKYTRACK_SCENES_DIR;
  CLI::App* tracklets = dataset->add_subcommand(
      "tracklets",
      "Simulate randomized scenes (1-20 entities with turns, stops, groups and crossings; orbit, "
      "racetrack and waypoint flights; stare, follow and scripted gimbals; zoom; detection gaps, "
      "blur, noise, illumination) and write each as a MOTChallenge sequence plus tracklets.csv "
      "(per entity and frame: truth box, linked detection), chips/ (100x100) and context/ (64x64) "
      "of every detection, and manifest.json with the train / validation / test split by "
      "sequence (docs/tracklets.md). The same options give identical files.");
  tracklets->add_option("--out", t->out_dir, "dataset folder (created if needed)")->required();
  tracklets->add_option("--sequences", t->sequences, "number of sequences (3-10000)")
      ->capture_default_str();
  tracklets->add_option("--seed", t->seed, "random seed")->capture_default_str();
  tracklets->add_option("--frames", t->frames, "frames per sequence (16-5000)")->capture_default_str();
  tracklets->add_option("--width", t->width_px, "rendered frame width")->capture_default_str();
  tracklets->add_option("--height", t->height_px, "rendered frame height")->capture_default_str();
  tracklets->add_flag("--images", t->write_images, "also keep each sequence's frames in img1/");
  tracklets->add_option("--validation-fraction", t->validation_fraction,
                        "share of the sequences in the validation split (0-0.5)")
      ->capture_default_str();
  tracklets->add_option("--test-fraction", t->test_fraction,
                        "share of the sequences in the test split (0.05-0.5)")
      ->capture_default_str();
  tracklets->add_option("--road-fraction", t->road_fraction,
                        "share of the sequences with a road crossing the area and 1-3 vehicles "
                        "at 15-30 m/s driving it across the view and out (0-1)")
      ->capture_default_str();
  tracklets->add_option("--hill-fraction", t->hill_fraction,
                        "share of the sequences on hilly ground, a height field of 3-15 m "
                        "amplitude (0-1)")
      ->capture_default_str();
  tracklets->add_option("--small-fraction", t->small_fraction,
                        "share of the sequences seen through a wide view: people 5-12 px tall, "
                        "detected now and then (detector half-area 20-80 px^2) (0-1)")
      ->capture_default_str();
  tracklets->add_option("--assets", t->assets_dir, "folder of the meshes")->capture_default_str();
  auto tquiet = std::make_shared<bool>(false);
  tracklets->add_flag("--quiet", *tquiet, "No progress on stderr (default: a bar on a terminal, a "
                                          "line per tenth otherwise)");
  auto ts = std::make_shared<TrackletSlurmArgs>();
  tracklets->add_flag("--slurm", ts->slurm,
                      "Write DIR/plan.json and submit the sequences without a record as a Slurm job "
                      "array (task K runs shard K) and a merge job that writes manifest.json "
                      "(docs/cluster.md); DIR must be on a shared file system");
  tracklets->add_flag("--plan-only", ts->plan_only,
                      "Write DIR/plan.json and stop (run shards with dataset tracklets-task)");
  tracklets->add_option("--shard-size", ts->shard_size,
                        "With --slurm / --plan-only: sequences per shard (default: "
                        "ceil(sequences / 1000), so an array has at most 1000 tasks)")
      ->check(IntegerIn(1, 10000));
  tracklets->add_option("--partition", ts->options.partition, "With --slurm: the partition");
  tracklets->add_option("--array-parallel", ts->options.array_parallel,
                        "With --slurm: at most K array tasks at once (default: no limit)")
      ->check(IntegerIn(1, 100000));
  tracklets->add_option("--sbatch-option", ts->options.sbatch_options,
                        "With --slurm: an extra sbatch option for both jobs; repeatable")
      ->allow_extra_args(false);
  tracklets->add_flag("--dry-run", ts->options.dry_run,
                      "With --slurm: write the plan and scripts, print the sbatch commands");
  tracklets->callback([t, tquiet, ts, tracklets] {
    const bool slurm_only = tracklets->get_option("--partition")->count() > 0 ||
                            tracklets->get_option("--array-parallel")->count() > 0 ||
                            tracklets->get_option("--sbatch-option")->count() > 0 ||
                            tracklets->get_option("--dry-run")->count() > 0;
    if (!ts->slurm && slurm_only)
      throw InputError("skytrack dataset tracklets",
                       "--partition, --array-parallel, --sbatch-option and --dry-run are for --slurm");
    if (!ts->slurm && !ts->plan_only && ts->shard_size > 0)
      throw InputError("skytrack dataset tracklets", "--shard-size is for --slurm and --plan-only");
    if (ts->slurm && ts->plan_only)
      throw InputError("skytrack dataset tracklets", "give --slurm or --plan-only, not both");
    if (ts->slurm || ts->plan_only) {
      SubmitTracklets(*t, *ts);
      return;
    }
    Progress bar("dataset", "sequences", ProgressStyleFor(*tquiet));
    const learn::TrackletDatasetSummary s =
        learn::GenerateTrackletDataset(*t, [&bar](int k, int n) { bar.Update(k, n); });
    std::cout << "wrote " << t->out_dir << ": " << s.sequences << " sequences ("
              << s.train_sequences << " train, " << s.validation_sequences << " validation, "
              << s.test_sequences << " test), " << s.entity_frames << " entity-frames ("
              << s.detected_entity_frames << " detected), " << s.detections << " detections\n";
  });

  auto task_dir = std::make_shared<std::string>();
  auto task_index = std::make_shared<int>(-1);
  CLI::App* task = dataset->add_subcommand(
      "tracklets-task", "Write shard K of the tracklet dataset planned in DIR (its sequences "
                        "without a complete record; what a Slurm array task runs)");
  task->add_option("dir", *task_dir, "Dataset folder holding plan.json")->required();
  task->add_option("--index", *task_index, "Shard K (0-based)")->required()->check(IntegerIn(0, 100000000));
  task->callback([task_dir, task_index] {
    const learn::TrackletPlan plan = learn::ReadTrackletPlan(*task_dir);
    learn::GenerateTrackletShard(plan, *task_index);
    std::cout << "wrote shard " << *task_index << " of " << plan.options.out_dir << '\n';
  });

  auto merge_dir = std::make_shared<std::string>();
  CLI::App* merge = dataset->add_subcommand(
      "tracklets-merge", "Write DIR/manifest.json from the sequences' records when every sequence "
                         "of DIR/plan.json is complete; else list the missing ones and their "
                         "shards (exit 1, no manifest)");
  merge->add_option("dir", *merge_dir, "Dataset folder holding plan.json")->required();
  merge->callback([merge_dir] {
    const learn::TrackletPlan plan = learn::ReadTrackletPlan(*merge_dir);
    PrintTrackletMerge(plan, learn::MergeTrackletDataset(plan));
  });
}

}  // namespace skytrack::app
