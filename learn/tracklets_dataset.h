#pragma once
// The writer of the DeepEKF training sequences (`skytrack dataset tracklets`, docs/tracklets.md):
// draws the scenes, simulates them and writes the dataset laid out as tracklets_format.h says,
// in one process or in shards (plan -> shards -> merge). No torch here.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "learn/tracklets_format.h"

namespace skytrack::learn {

struct TrackletDatasetOptions {
  std::string out_dir;          // required
  std::string assets_dir;       // the scenes/ folder with the meshes, required
  int sequences = 40;           // [3, 10000]
  uint64_t seed = 1;
  int frames = 150;             // frames per sequence, [16, 5000]
  int width_px = 640;           // rendered frame size, [64, 4096]
  int height_px = 480;
  bool write_images = false;    // also keep img1/ (MOTChallenge frames)
  // The split is by sequence, a seeded shuffle: round(fraction * sequences) test sequences
  // (at least 1), then as many validation sequences (at least 1 unless the fraction is 0), the
  // rest train (at least 1; validation, then test, shrink to make room).
  double validation_fraction = 0.15;  // of the sequences, by sequence, [0, 0.5]
  double test_fraction = 0.15;        // [0.05, 0.5]
  // Extra coverage per sequence (TrackletSceneOptions): a road with fast vehicles, hilly
  // ground, a wide view of few-pixel people detected now and then. Each in [0, 1]; 0 (the
  // default) draws the scenes as before these options existed.
  double road_fraction = 0;
  double hill_fraction = 0;
  double small_fraction = 0;

  // Checks every field; on failure writes "FIELD: VALUE: RULE" to *error.
  bool IsValid(std::string* error) const;
};

struct TrackletDatasetSummary {
  int sequences = 0, train_sequences = 0, validation_sequences = 0, test_sequences = 0;
  long entity_frames = 0;      // tracklets.csv rows
  long detections = 0;         // det.txt rows (true and clutter)
  long detected_entity_frames = 0;
};

// Writes the dataset (MakeTrackletPlan, every GenerateTrackletSequence, MergeTrackletDataset; no
// plan.json). Throws InputError for invalid options or an unwritable folder; a scene the
// randomizer drew that fails scenario validation is its bug (std::logic_error). manifest.json
// is removed first and written last: a folder without it is incomplete. Sequence i is the same
// whatever --sequences is (its seed is the i-th draw); the split depends on the count.
// progress(done, total) after each sequence.
TrackletDatasetSummary GenerateTrackletDataset(const TrackletDatasetOptions& options,
                                               const std::function<void(int, int)>& progress = {});

// ---- Sharded generation (docs/cluster.md): plan -> shards -> merge, through files ----
// DIR/plan.json            format "skytrack-tracklets-plan-1": the options, the assets folder,
//                          the shard size, per sequence its name, seed and split
// DIR/SEQ/sequence.json    written last when sequence SEQ is complete (removed first when it is
//                          rewritten): its manifest entry less the split, and "key", the hash
//                          of the seed and the options that shape one sequence; a record with
//                          another key is stale and does not count
// GenerateTrackletDataset is the same steps in one process, so a sharded dataset is byte for
// byte the local one (plus plan.json and slurm/).
inline constexpr const char* kTrackletPlanFile = "plan.json";
inline constexpr const char* kTrackletPlanFormat = "skytrack-tracklets-plan-1";
inline constexpr const char* kTrackletSequenceRecordFile = "sequence.json";

struct TrackletPlan {
  TrackletDatasetOptions options;  // out_dir and assets_dir absolute
  std::vector<uint64_t> seeds;     // per sequence
  std::vector<Split> splits;       // per sequence
  int shard_size = 1;              // shard K: sequences [K * shard_size, (K + 1) * shard_size)
  int shards() const;
};

struct TrackletMergeResult {
  TrackletDatasetSummary summary;  // of the complete sequences
  std::vector<int> missing;        // sequence indices without a (current) record
  bool written = false;            // manifest.json written (only when none is missing)
};

// The seeds and the split (InputError for invalid options or shard size < 1).
TrackletPlan MakeTrackletPlan(const TrackletDatasetOptions& options, int shard_size);
// Creates the folder, removes manifest.json, writes plan.json.
void WriteTrackletPlan(const TrackletPlan& plan);
// Reads DIR/plan.json (InputError naming the file and what is wrong).
TrackletPlan ReadTrackletPlan(const std::string& dir);
// Writes sequence `index` (its folder, then its record).
void GenerateTrackletSequence(const TrackletPlan& plan, int index);
// The sequences of shard `shard` that have no current record (InputError for a bad shard).
void GenerateTrackletShard(const TrackletPlan& plan, int shard);
// Sequences without a current record, and the shards holding them (ascending).
std::vector<int> TrackletSequencesToRun(const TrackletPlan& plan);
std::vector<size_t> TrackletShardsToRun(const TrackletPlan& plan);
// Reads every record; writes manifest.json last, only when every sequence is complete (a
// dataset with a hole must not look complete), else removes it.
TrackletMergeResult MergeTrackletDataset(const TrackletPlan& plan);

}  // namespace skytrack::learn
