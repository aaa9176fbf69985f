#pragma once
// The DeepEKF training sequences (`skytrack dataset tracklets`, docs/tracklets.md) and their
// loader. No torch here.
//
// DIR/manifest.json             format "skytrack-tracklets-1", every option, per sequence its
//                               name, seed, split and what the randomizer drew
// DIR/SEQ/                      a MOTChallenge sequence as `skytrack simulate` writes it
//                               (seqinfo.ini, gt/gt.txt, det/det.txt, metadata.csv,
//                               events.csv, scenario.resolved.yaml; img1/ only with --images)
// DIR/SEQ/tracklets.csv         per entity and frame in gt, what the model reads:
//   frame,id,class,visibility,truth_x,truth_y,truth_w,truth_h,det_index,det_x,det_y,det_w,det_h,det_score
//   det_index: 0-based position of the entity's detection among the frame's det.txt rows (file
//   order), -1 when the detector missed it (det_* empty then). Frame order, then id order.
// DIR/SEQ/chips/FFFFFF.png      the frame's detection chips (tracker::CutChipPixels of each
//                               det.txt row of the frame, in file order) side by side:
//                               (100 * n) x 100, BGR (8-bit PNG); absent when the frame has
//                               no detection
// DIR/SEQ/context/FFFFFF.png    the same for the context crops (tracker::CutContextPixels),
//                               (64 * n) x 64
// Chips and context crops are cut from the frame as the tracker reads it (the simulator's JPEG,
// decoded), so the model trains on exactly what `skytrack track` hands it. Metadata of a row is
// metadata.csv's row of its frame.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/types.h"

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

enum class Split { kTrain, kValidation, kTest };
const char* ToString(Split split);  // "train", "validation", "test"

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

// One det.txt row of a frame, linked to the entity it came from.
struct TrackletDetection {
  Detection detection;
  int entity = 0;               // gt id it came from, 0 for clutter
};

// One tracklets.csv row.
struct TrackletStep {
  int frame = 0;
  int id = 0;
  int class_id = 1;
  double visibility = 0;
  BoundingBox truth;
  int det_index = -1;           // into TrackletSequence::detections[frame - 1]
};

// One sequence of the dataset, read whole (boxes, metadata); chips and context crops are read
// per frame on demand.
class TrackletSequence {
 public:
  // Reads DIR/SEQ (seqinfo.ini, det.txt, metadata.csv, tracklets.csv). InputError naming the file,
  // line, field and rule on anything malformed (e.g. a det_index past the frame's detections).
  TrackletSequence(std::string dir, Split split);

  const std::string& dir() const { return dir_; }
  const std::string& name() const { return info_.name; }
  Split split() const { return split_; }
  const SequenceInfo& info() const { return info_; }
  int num_frames() const { return info_.length_frames; }
  // metadata()[f - 1]: frame f's row (every frame has one).
  const std::vector<FrameMetadata>& metadata() const { return metadata_; }
  // detections()[f - 1]: frame f's det.txt rows in file order, with their entity.
  const std::vector<std::vector<TrackletDetection>>& detections() const { return detections_; }
  // Entity ids present (ascending) and, per id, its steps in frame order.
  const std::vector<int>& entity_ids() const { return entity_ids_; }
  const std::vector<TrackletStep>& steps(int id) const;

  // The frame's chips / context crops, one per detection in detections()[frame - 1] order
  // (100x100 / 64x64 CV_8UC3 BGR). Empty vector for a frame without detections. InputError when
  // the PNG is missing or its size does not match the frame's detections.
  std::vector<cv::Mat> Chips(int frame) const;
  std::vector<cv::Mat> Contexts(int frame) const;

 private:
  std::string dir_;
  Split split_;
  SequenceInfo info_;
  std::vector<FrameMetadata> metadata_;
  std::vector<std::vector<TrackletDetection>> detections_;
  std::vector<int> entity_ids_;
  std::vector<std::vector<TrackletStep>> steps_;  // index = position in entity_ids_
};

// The dataset: manifest.json and every sequence of the requested splits.
class TrackletDataset {
 public:
  // InputError naming the file when DIR/manifest.json is missing or not this format.
  explicit TrackletDataset(const std::string& dir);
  const std::string& dir() const { return dir_; }
  // Names of the sequences of one split, manifest order.
  std::vector<std::string> SequenceNames(Split split) const;
  // Loads one split's sequences.
  std::vector<TrackletSequence> Load(Split split) const;
  // manifest.json, verbatim.
  const std::string& manifest_text() const { return manifest_; }

 private:
  std::string dir_;
  std::string manifest_;
  std::vector<std::pair<std::string, Split>> sequences_;
};

// A sub-sequence drawn for training or evaluation (the paper's dataloader): the entity's last
// input_length frames before `last_input_frame` (inclusive), and the frame `horizon_frames` later
// on which it must be associated. Frames of the input window where the entity was not detected
// are gaps the model sees as such.
struct TrackletSample {
  int sequence = 0;             // index into the vector of sequences given to the sampler
  int entity = 0;               // gt id
  int first_input_frame = 0;
  int last_input_frame = 0;     // the entity is detected on this frame
  int target_frame = 0;         // last_input_frame + horizon; the entity is detected on it
  int horizon_frames() const { return target_frame - last_input_frame; }
  int input_length() const { return last_input_frame - first_input_frame + 1; }
};

struct SamplerOptions {
  int min_input = 2, max_input = 16;       // input length in frames, [1, 64], min <= max
  int min_horizon = 1, max_horizon = 15;   // frames ahead, [1, 64], min <= max
  int min_detections_in_input = 2;         // detected frames in the window, [1, max_input]

  // Checks every field; on failure writes "FIELD: VALUE: RULE" to *error.
  bool IsValid(std::string* error) const;
};

// The candidates are every (sequence, entity, last input frame L) such that the entity is
// detected on L, on at least one frame L + h with h in [min_horizon, max_horizon] and
// L + h <= num_frames, and some input length in [min_input, max_input] gives a window
// [L - len + 1, L] that starts no earlier than the entity's first detected frame and holds at
// least min_detections_in_input detected frames. Each of the `count` samples (drawn with
// replacement, so repeats happen) picks a candidate uniformly, then a valid horizon uniformly,
// then a valid input length uniformly: three draws of sim/pipeline/random.h's Uniform01 from
// std::mt19937_64(seed), so the same inputs give the same samples. No candidate: an empty vector
// (not an error). InputError for invalid options (SamplerOptions::IsValid) or a negative count.
std::vector<TrackletSample> DrawSamples(const std::vector<TrackletSequence>& sequences,
                                        const SamplerOptions& options, int count, uint64_t seed);

}  // namespace skytrack::learn
