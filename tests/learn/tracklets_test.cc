// The DeepEKF training sequences (learn/tracklets.h): determinism, agreement of tracklets.csv with
// gt.txt / det.txt and of the chip strips with what the tracker cuts, the split by sequence, the
// strict loader, the sampler's windows, and the command's bad options.
#include "learn/tracklets.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/mot_io.h"
#include "tests/common/command.h"
#include "tests/common/error_of.h"
#include "tests/learn/test_data.h"
#include "tracker/sequence.h"

namespace skytrack::learn {
namespace {

namespace fs = std::filesystem;
using skytrack::testing::Slurp;

TrackletDatasetOptions Tiny(const std::string& out_dir) {
  TrackletDatasetOptions o;
  o.out_dir = out_dir;
  o.assets_dir = SKYTRACK_SCENES_DIR;
  o.sequences = 4;
  o.frames = 24;
  o.width_px = 160;
  o.height_px = 120;
  o.seed = 5;
  return o;
}

// Every file under `dir`, relative, sorted.
std::vector<std::string> Files(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir).string());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::vector<std::string>> CsvRows(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::vector<std::string>> rows;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.push_back("");
    rows.push_back(f);
  }
  return rows;
}

// One dataset with frame images for the tests that read it (made once).
class TrackletDatasetTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(testing::FreshDir("tracklets_shared"));
    TrackletDatasetOptions o = Tiny(*dir_);
    o.write_images = true;
    summary_ = GenerateTrackletDataset(o);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string* dir_;
  static TrackletDatasetSummary summary_;
};
std::string* TrackletDatasetTest::dir_ = nullptr;
TrackletDatasetSummary TrackletDatasetTest::summary_;

TEST(TrackletDatasetOptions, EachBadFieldIsNamedWithItsValueAndRule) {
  std::string error;
  TrackletDatasetOptions o = Tiny("/tmp/x");
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.sequences = 2;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--sequences: 2: must be in [3, 10000]");
  o = Tiny("/tmp/x");
  o.frames = 15;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--frames: 15: must be in [16, 5000]");
  o = Tiny("/tmp/x");
  o.test_fraction = 0.01;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--test-fraction: 0.01: must be in [0.05, 0.5]");
  o = Tiny("");
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "--out: \"\": required");
}

TEST(TrackletDatasetGenerate, TheSameOptionsGiveByteIdenticalFilesAnotherSeedOthers) {
  const std::string a = testing::FreshDir("tracklets_a"), b = testing::FreshDir("tracklets_b");
  const std::string c = testing::FreshDir("tracklets_c");
  int calls = 0;
  const TrackletDatasetSummary sa = GenerateTrackletDataset(Tiny(a), [&](int done, int total) {
    ++calls;
    EXPECT_EQ(done, calls);
    EXPECT_EQ(total, 4);
  });
  EXPECT_EQ(calls, 4) << "progress after each sequence";
  GenerateTrackletDataset(Tiny(b));
  const std::vector<std::string> files = Files(a);
  ASSERT_EQ(files, Files(b));
  ASSERT_GT(files.size(), 4u * 7u);
  for (const std::string& f : files) EXPECT_EQ(Slurp(fs::path(a) / f), Slurp(fs::path(b) / f)) << f;
  EXPECT_FALSE(fs::exists(fs::path(a) / "seq00001" / "img1")) << "img1/ only with write_images";
  EXPECT_EQ(sa.sequences, 4);
  EXPECT_GT(sa.detected_entity_frames, 0);

  TrackletDatasetOptions other = Tiny(c);
  other.seed = 6;
  GenerateTrackletDataset(other);
  EXPECT_NE(Slurp(fs::path(a) / "seq00001/det/det.txt"), Slurp(fs::path(c) / "seq00001/det/det.txt"));
  EXPECT_NE(Slurp(fs::path(a) / "seq00001/gt/gt.txt"), Slurp(fs::path(c) / "seq00001/gt/gt.txt"));

  // Sequence i does not depend on the count: the first 3 of a 3-sequence dataset are the same.
  const std::string d = testing::FreshDir("tracklets_d");
  TrackletDatasetOptions three = Tiny(d);
  three.sequences = 3;
  GenerateTrackletDataset(three);
  for (const char* f : {"seq00002/tracklets.csv", "seq00003/det/det.txt", "seq00001/scenario.resolved.yaml"})
    EXPECT_EQ(Slurp(fs::path(a) / f), Slurp(fs::path(d) / f)) << f;
  for (const auto& p : {a, b, c, d}) fs::remove_all(p);
}

TEST_F(TrackletDatasetTest, TrackletsCsvIsTheGtRowsWithTheirDetTxtRowsAndTheStripsHoldOneCropPerDetection) {
  const nlohmann::json manifest = nlohmann::json::parse(Slurp(fs::path(*dir_) / "manifest.json"));
  ASSERT_EQ(manifest["format"], "skytrack-tracklets-1");
  ASSERT_EQ(manifest["sequences"].size(), 4u);
  long entity_frames = 0, detected = 0, detections = 0;
  for (const auto& entry : manifest["sequences"]) {
    const fs::path seq = fs::path(*dir_) / entry["name"].get<std::string>();
    const auto gt = ReadGroundTruth((seq / "gt/gt.txt").string());
    const auto det = ReadDetections((seq / "det/det.txt").string());
    const auto rows = CsvRows(seq / "tracklets.csv");
    ASSERT_EQ(rows.size(), gt.size()) << seq;
    std::map<int, std::vector<Detection>> det_by_frame;
    for (const Detection& d : det) det_by_frame[d.frame].push_back(d);
    std::map<int, std::set<int>> used;  // frame -> det_index
    for (size_t i = 0; i < rows.size(); ++i) {
      const auto& r = rows[i];
      ASSERT_EQ(r.size(), 14u) << seq << " row " << i;
      EXPECT_EQ(std::stoi(r[0]), gt[i].frame);
      EXPECT_EQ(std::stoi(r[1]), gt[i].id);
      EXPECT_EQ(std::stoi(r[2]), gt[i].class_id);
      EXPECT_EQ(std::stod(r[3]), gt[i].visibility);
      EXPECT_EQ(std::stod(r[4]), gt[i].box.x_px);
      EXPECT_EQ(std::stod(r[5]), gt[i].box.y_px);
      EXPECT_EQ(std::stod(r[6]), gt[i].box.w_px);
      EXPECT_EQ(std::stod(r[7]), gt[i].box.h_px);
      const int k = std::stoi(r[8]);
      if (k < 0) {
        for (int c = 9; c < 14; ++c) EXPECT_EQ(r[size_t(c)], "") << seq << " row " << i;
        continue;
      }
      const auto& frame_dets = det_by_frame[gt[i].frame];
      ASSERT_LT(size_t(k), frame_dets.size()) << seq << " row " << i;
      EXPECT_TRUE(used[gt[i].frame].insert(k).second) << "one entity per detection";
      const Detection& d = frame_dets[size_t(k)];
      EXPECT_EQ(std::stod(r[9]), d.box.x_px);
      EXPECT_EQ(std::stod(r[10]), d.box.y_px);
      EXPECT_EQ(std::stod(r[11]), d.box.w_px);
      EXPECT_EQ(std::stod(r[12]), d.box.h_px);
      EXPECT_EQ(std::stod(r[13]), d.score);
      // The link is the right entity: the detection (the visible box, jittered) lies on its
      // truth box.
      const BoundingBox& t = gt[i].box;
      EXPECT_GT(d.box.cx_px(), t.x_px - 0.5 * t.w_px - 2);
      EXPECT_LT(d.box.cx_px(), t.x_px + 1.5 * t.w_px + 2);
      EXPECT_GT(d.box.cy_px(), t.y_px - 0.5 * t.h_px - 2);
      EXPECT_LT(d.box.cy_px(), t.y_px + 1.5 * t.h_px + 2);
      ++detected;
    }
    entity_frames += long(rows.size());
    detections += long(det.size());
    // One strip per frame with detections, 100 (64) px per detection, none for the others.
    const int frames = ReadSequenceInfo((seq / "seqinfo.ini").string()).length_frames;
    for (int f = 1; f <= frames; ++f) {
      char name[16];
      std::snprintf(name, sizeof name, "%06d.png", f);
      const size_t n = det_by_frame.count(f) ? det_by_frame[f].size() : 0;
      if (n == 0) {
        EXPECT_FALSE(fs::exists(seq / "chips" / name)) << seq << " frame " << f;
        continue;
      }
      const cv::Mat chips = cv::imread((seq / "chips" / name).string(), cv::IMREAD_UNCHANGED);
      const cv::Mat context = cv::imread((seq / "context" / name).string(), cv::IMREAD_UNCHANGED);
      EXPECT_EQ(chips.cols, 100 * int(n)) << seq << " frame " << f;
      EXPECT_EQ(chips.rows, 100);
      EXPECT_EQ(chips.type(), CV_8UC3);
      EXPECT_EQ(context.cols, 64 * int(n));
      EXPECT_EQ(context.rows, 64);
    }
  }
  EXPECT_EQ(entity_frames, summary_.entity_frames);
  EXPECT_EQ(detected, summary_.detected_entity_frames);
  EXPECT_EQ(detections, summary_.detections);
  EXPECT_GT(detected, 20);
}

TEST_F(TrackletDatasetTest, ChipsAndContextsAreWhatTheTrackerCutsFromTheSequence) {
  int compared = 0;
  for (const char* name : {"seq00001", "seq00002", "seq00003", "seq00004"}) {
    const std::string seq = (fs::path(*dir_) / name).string();
    const tracker::SequenceReader reader(seq);
    ASSERT_TRUE(reader.has_images());
    const TrackletSequence ts(seq, Split::kTrain);
    for (int f = 1; f <= reader.num_frames(); ++f) {
      const tracker::FrameInput in = reader.ReadFrame(f);
      const auto chips = ts.Chips(f), contexts = ts.Contexts(f);
      ASSERT_EQ(chips.size(), in.observations.size()) << name << " frame " << f;
      ASSERT_EQ(contexts.size(), in.observations.size());
      for (size_t i = 0; i < chips.size(); ++i) {
        ASSERT_EQ(chips[i].size(), in.observations[i].chip_pixels.size());
        EXPECT_EQ(cv::norm(chips[i], in.observations[i].chip_pixels, cv::NORM_INF), 0)
            << name << " frame " << f << " detection " << i;
        EXPECT_EQ(cv::norm(contexts[i], in.observations[i].context_pixels, cv::NORM_INF), 0);
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 20);
}

TEST_F(TrackletDatasetTest, TheLoaderLinksDetectionsToEntitiesAndSplitsBySequence) {
  const TrackletDataset data(*dir_);
  std::set<std::string> all;
  size_t total = 0;
  for (Split split : {Split::kTrain, Split::kValidation, Split::kTest}) {
    const auto names = data.SequenceNames(split);
    EXPECT_GE(names.size(), 1u) << ToString(split);
    total += names.size();
    for (const auto& n : names) EXPECT_TRUE(all.insert(n).second) << n << " in two splits";
    const auto seqs = data.Load(split);
    ASSERT_EQ(seqs.size(), names.size());
    for (const TrackletSequence& s : seqs) {
      EXPECT_EQ(s.split(), split);
      EXPECT_EQ(int(s.metadata().size()), s.num_frames());
      EXPECT_EQ(s.num_frames(), 24);
      long linked = 0;
      for (int id : s.entity_ids())
        for (const TrackletStep& st : s.steps(id)) {
          EXPECT_EQ(st.id, id);
          if (st.det_index < 0) continue;
          EXPECT_EQ(s.detections()[size_t(st.frame - 1)][size_t(st.det_index)].entity, id);
          ++linked;
        }
      long with_entity = 0;
      for (const auto& frame : s.detections())
        for (const TrackletDetection& d : frame) with_entity += d.entity != 0;
      EXPECT_EQ(linked, with_entity) << "the other detections are clutter (entity 0)";
    }
  }
  EXPECT_EQ(total, 4u);
  EXPECT_THROW(TrackletSequence((fs::path(*dir_) / "seq00001").string(), Split::kTrain).steps(999),
               std::out_of_range);
}

// Sharded generation (docs/cluster.md): plan, shards in any order, merge give the local dataset
// byte for byte; a sequence without its record (half-written, stale) is what is left to run, and
// the merge writes no manifest until every sequence is complete.
TEST(TrackletDatasetShards, ShardsInAnyOrderThenTheMergeGiveTheLocalDatasetByteForByte) {
  const std::string local = testing::FreshDir("tracklets_local"), sharded = testing::FreshDir("tracklets_sharded");
  GenerateTrackletDataset(Tiny(local));
  const TrackletPlan plan = MakeTrackletPlan(Tiny(sharded), 3);
  ASSERT_EQ(plan.shards(), 2);
  WriteTrackletPlan(plan);
  const TrackletPlan read = ReadTrackletPlan(sharded);
  EXPECT_EQ(read.seeds, plan.seeds);
  EXPECT_EQ(read.shard_size, 3);
  EXPECT_EQ(TrackletShardsToRun(read), (std::vector<size_t>{0, 1}));

  GenerateTrackletShard(read, 1);
  EXPECT_EQ(TrackletShardsToRun(read), (std::vector<size_t>{0}));
  TrackletMergeResult m = MergeTrackletDataset(read);
  EXPECT_FALSE(m.written);
  EXPECT_EQ(m.missing, (std::vector<int>{0, 1, 2}));
  EXPECT_FALSE(fs::exists(fs::path(sharded) / "manifest.json")) << "a dataset with holes has no manifest";

  GenerateTrackletShard(read, 0);
  m = MergeTrackletDataset(read);
  ASSERT_TRUE(m.written);
  EXPECT_TRUE(m.missing.empty());
  std::vector<std::string> files = Files(sharded);
  files.erase(std::remove(files.begin(), files.end(), std::string(kTrackletPlanFile)), files.end());
  ASSERT_EQ(files, Files(local));
  for (const std::string& f : files) EXPECT_EQ(Slurp(fs::path(local) / f), Slurp(fs::path(sharded) / f)) << f;

  // A lost record (a killed shard) or one of other options: that sequence's shard runs again.
  fs::remove(fs::path(sharded) / "seq00002" / kTrackletSequenceRecordFile);
  EXPECT_EQ(TrackletSequencesToRun(read), (std::vector<int>{1}));
  TrackletDatasetOptions bigger = Tiny(sharded);
  bigger.frames = 32;
  EXPECT_EQ(TrackletSequencesToRun(MakeTrackletPlan(bigger, 3)).size(), 4u) << "records of other options are stale";
  EXPECT_THROW(GenerateTrackletShard(read, 2), InputError);
  for (const auto& p : {local, sharded}) fs::remove_all(p);
}

TEST(TrackletDatasetGenerate, TheSplitIsBySequenceAndAZeroValidationFractionLeavesNone) {
  const std::string dir = testing::FreshDir("tracklets_split");
  TrackletDatasetOptions o = Tiny(dir);
  o.sequences = 5;
  o.frames = 16;
  o.width_px = 64;
  o.height_px = 64;
  o.validation_fraction = 0;
  o.test_fraction = 0.2;
  const TrackletDatasetSummary s = GenerateTrackletDataset(o);
  EXPECT_EQ(s.validation_sequences, 0);
  EXPECT_EQ(s.test_sequences, 1);
  EXPECT_EQ(s.train_sequences, 4);
  const TrackletDataset data(dir);
  EXPECT_TRUE(data.SequenceNames(Split::kValidation).empty());
  EXPECT_EQ(data.SequenceNames(Split::kTest).size(), 1u);
  fs::remove_all(dir);
}

// --- Strict reading ---------------------------------------------------------------------------

// A copy of one sequence of the shared dataset, to break.
fs::path CopySequence(const std::string& from, const std::string& name) {
  const fs::path to = testing::FreshDir(name);
  fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  return to;
}

void ReplaceLine(const fs::path& file, int line_no, const std::string& text) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  lines.at(size_t(line_no - 1)) = text;
  std::ofstream out(file);
  for (const auto& l : lines) out << l << "\n";
}

std::string LoadError(const fs::path& seq) {
  return skytrack::testing::ErrorOf([&] { TrackletSequence s(seq.string(), Split::kTrain); });
}

TEST_F(TrackletDatasetTest, ACorruptTrackletsCsvIsAnErrorNamingFileLineFieldAndRule) {
  const fs::path seq = CopySequence((fs::path(*dir_) / "seq00001").string(), "tracklets_bad");
  const fs::path csv = seq / "tracklets.csv";
  const std::string good = Slurp(csv);
  // A detected row to corrupt (line numbers count the header as 1).
  const auto rows = CsvRows(csv);
  int detected_line = 0, missed_line = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i][8] != "-1" && detected_line == 0) detected_line = int(i) + 2;
    if (rows[i][8] == "-1" && missed_line == 0) missed_line = int(i) + 2;
  }
  ASSERT_GT(detected_line, 0);
  ASSERT_GT(missed_line, 0);
  auto row_with = [&](int line, size_t col, const std::string& value) {
    auto r = rows[size_t(line - 2)];
    r[col] = value;
    std::string text;
    for (size_t c = 0; c < r.size(); ++c) text += (c ? "," : "") + r[c];
    return text;
  };
  struct Case {
    int line;
    std::string text, field, rule;
  };
  const std::vector<Case> cases = {
      {detected_line, row_with(detected_line, 8, "99"), "det_index", "must be -1 or in [0, "},
      {detected_line, row_with(detected_line, 9, "12345"), "det_x", "does not match det.txt"},
      {detected_line, row_with(detected_line, 3, "1.5"), "visibility", "must be in [0, 1]"},
      {missed_line, row_with(missed_line, 0, "abc"), "frame", "must be a number"},
      {missed_line, row_with(missed_line, 9, "3"), "det_x", "must be empty when det_index is -1"},
      {missed_line, "1,2,3", "columns", "expected 14"},
  };
  for (const Case& c : cases) {
    std::ofstream(csv) << good;
    ReplaceLine(csv, c.line, c.text);
    const std::string what = LoadError(seq);
    EXPECT_NE(what.find(csv.string() + ":" + std::to_string(c.line) + ":"), std::string::npos) << what;
    EXPECT_NE(what.find(c.field + ": "), std::string::npos) << what;
    EXPECT_NE(what.find(c.rule), std::string::npos) << what;
  }
  // A file cut inside its last row; a wrong header.
  std::ofstream(csv) << good.substr(0, good.size() - 3);
  EXPECT_NE(LoadError(seq).find("cut part-way"), std::string::npos) << LoadError(seq);
  std::ofstream(csv) << "frame,id\n";
  EXPECT_NE(LoadError(seq).find(csv.string() + ":1:"), std::string::npos) << LoadError(seq);
  // A missing chip strip is named when the frame is read.
  std::ofstream(csv) << good;
  const TrackletSequence ts(seq.string(), Split::kTrain);
  int frame = 0;
  for (int f = 1; f <= ts.num_frames() && frame == 0; ++f)
    if (!ts.detections()[size_t(f - 1)].empty()) frame = f;
  ASSERT_GT(frame, 0);
  char name[16];
  std::snprintf(name, sizeof name, "%06d.png", frame);
  fs::remove(seq / "chips" / name);
  try {
    ts.Chips(frame);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((seq / "chips" / name).string()), std::string::npos) << e.what();
  }
  fs::remove_all(seq);
}

TEST(TrackletDatasetLoad, AFolderWithoutManifestOrOfAnotherFormatIsAnErrorNamingTheFile) {
  const std::string dir = testing::FreshDir("tracklets_nomanifest");
  try {
    TrackletDataset d(dir);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.json"), std::string::npos) << e.what();
  }
  std::ofstream(fs::path(dir) / "manifest.json") << R"({"format": "skytrack-reid-dataset-1"})";
  try {
    TrackletDataset d(dir);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("format"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// --- The sampler ------------------------------------------------------------------------------

// A hand-made sequence of 10 frames: entity 1 detected on frames 1, 2, 3, 5 and 8 (seen but
// missed on 4, 6, 7, 9, 10), entity 2 seen on 1..10 and never detected, one clutter detection
// on frame 4.
std::string HandMadeSequence() {
  const fs::path dir = testing::FreshDir("tracklets_hand");
  fs::create_directories(dir / "det");
  SequenceInfo info;
  info.name = "hand";
  info.frame_rate_hz = 5;
  info.length_frames = 10;
  info.image_width_px = 200;
  info.image_height_px = 100;
  WriteSequenceInfo((dir / "seqinfo.ini").string(), info);
  std::vector<FrameMetadata> md(10);
  for (int f = 1; f <= 10; ++f) {
    md[size_t(f - 1)].frame = f;
    md[size_t(f - 1)].sensor_hfov_deg = md[size_t(f - 1)].sensor_vfov_deg = 10;  // in (0, 180)
  }
  WriteMetadata((dir / "metadata.csv").string(), md);
  const std::set<int> detected = {1, 2, 3, 5, 8};
  std::vector<Detection> det;
  std::string csv =
      "frame,id,class,visibility,truth_x,truth_y,truth_w,truth_h,det_index,det_x,det_y,det_w,det_h,"
      "det_score\n";
  for (int f = 1; f <= 10; ++f) {
    if (f == 4) det.push_back({f, {150, 50, 5, 12}, 0.3, 1});
    const std::string truth = "," + std::to_string(10 + f) + ",20,4,10,";
    if (detected.count(f)) {
      det.push_back({f, {double(10 + f), 20.5, 4, 10}, 0.75, 1});
      csv += std::to_string(f) + ",1,1,1" + truth + "0," + std::to_string(10 + f) + ",20.5,4,10,0.75\n";
    } else {
      csv += std::to_string(f) + ",1,1,0.5" + truth + "-1,,,,,\n";
    }
    csv += std::to_string(f) + ",2,1,1,50,20,4,10,-1,,,,,\n";
  }
  WriteDetections((dir / "det" / "det.txt").string(), det);
  std::ofstream(dir / "tracklets.csv") << csv;
  return dir.string();
}

using SampleKey = std::tuple<int, int, int, int>;  // entity, first, last, target

TEST(DrawSamples, DrawsEveryAllowedWindowAndNothingElseUniformlyOverLastInputFrames) {
  const std::vector<TrackletSequence> seqs = {TrackletSequence(HandMadeSequence(), Split::kTrain)};
  ASSERT_EQ(seqs[0].detections()[3].size(), 1u);
  EXPECT_EQ(seqs[0].detections()[3][0].entity, 0) << "clutter";
  SamplerOptions o;
  o.min_input = 1;
  o.max_input = 3;
  o.min_horizon = 1;
  o.max_horizon = 2;
  o.min_detections_in_input = 1;
  // Last input frames with a detection 1-2 frames later: 1 (targets 2, 3), 2 (3), 3 (5); not 5
  // or 8. Windows start at or after frame 1 (the first detection) and hold <= 3 frames.
  const std::set<SampleKey> allowed = {{1, 1, 1, 2}, {1, 1, 1, 3}, {1, 2, 2, 3}, {1, 1, 2, 3},
                                       {1, 3, 3, 5}, {1, 2, 3, 5}, {1, 1, 3, 5}};
  const auto samples = DrawSamples(seqs, o, 6000, 42);
  ASSERT_EQ(samples.size(), 6000u);
  std::set<SampleKey> seen;
  std::map<int, int> by_last;
  for (const TrackletSample& s : samples) {
    EXPECT_EQ(s.sequence, 0);
    seen.insert({s.entity, s.first_input_frame, s.last_input_frame, s.target_frame});
    ++by_last[s.last_input_frame];
    EXPECT_GE(s.input_length(), o.min_input);
    EXPECT_LE(s.input_length(), o.max_input);
    EXPECT_GE(s.horizon_frames(), o.min_horizon);
    EXPECT_LE(s.horizon_frames(), o.max_horizon);
  }
  EXPECT_EQ(seen, allowed);
  for (int last : {1, 2, 3}) EXPECT_NEAR(by_last[last] / 6000.0, 1 / 3.0, 0.03) << last;
  // Deterministic per seed.
  const auto again = DrawSamples(seqs, o, 6000, 42), other = DrawSamples(seqs, o, 6000, 43);
  bool same = true, differs = false;
  for (size_t i = 0; i < samples.size(); ++i) {
    same = same && samples[i].first_input_frame == again[i].first_input_frame &&
           samples[i].target_frame == again[i].target_frame;
    differs = differs || samples[i].last_input_frame != other[i].last_input_frame;
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);

  // Two detections in the window: last 1 is out (a 1-frame window), last 2 needs both 1 and 2,
  // last 3 takes 2 or 3 frames.
  o.min_detections_in_input = 2;
  std::set<SampleKey> seen2;
  for (const TrackletSample& s : DrawSamples(seqs, o, 3000, 1))
    seen2.insert({s.entity, s.first_input_frame, s.last_input_frame, s.target_frame});
  EXPECT_EQ(seen2, (std::set<SampleKey>{{1, 1, 2, 3}, {1, 2, 3, 5}, {1, 1, 3, 5}}));
  // Horizons of 3-5 frames: 1 -> 5, 2 -> 5, 3 -> 8, 5 -> 8 (the frames between are gaps).
  o.min_detections_in_input = 1;
  o.min_horizon = 3;
  o.max_horizon = 5;
  std::set<SampleKey> seen3;
  for (const TrackletSample& s : DrawSamples(seqs, o, 4000, 1))
    seen3.insert({s.entity, s.first_input_frame, s.last_input_frame, s.target_frame});
  EXPECT_EQ(seen3, (std::set<SampleKey>{{1, 1, 1, 5}, {1, 2, 2, 5}, {1, 1, 2, 5}, {1, 3, 3, 8},
                                        {1, 2, 3, 8}, {1, 1, 3, 8}, {1, 5, 5, 8}, {1, 4, 5, 8},
                                        {1, 3, 5, 8}}));
  // Nothing allowed: empty, not an error; bad options: an error naming the field.
  o.min_horizon = 60;
  o.max_horizon = 64;
  EXPECT_TRUE(DrawSamples(seqs, o, 10, 1).empty());
  o.min_input = 5;
  o.max_input = 4;
  try {
    DrawSamples(seqs, o, 10, 1);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_input: 4"), std::string::npos) << e.what();
  }
}

TEST_F(TrackletDatasetTest, SamplesOfTheDatasetUseDetectedFramesForTheLastInputAndTheTarget) {
  const TrackletDataset data(*dir_);
  std::vector<TrackletSequence> seqs = data.Load(Split::kTrain);
  for (auto& s : data.Load(Split::kTest)) seqs.push_back(std::move(s));
  SamplerOptions o;
  o.min_input = 3;
  o.max_input = 8;
  o.min_horizon = 1;
  o.max_horizon = 5;
  o.min_detections_in_input = 2;
  const auto samples = DrawSamples(seqs, o, 500, 7);
  ASSERT_EQ(samples.size(), 500u);
  for (const TrackletSample& s : samples) {
    const TrackletSequence& q = seqs[size_t(s.sequence)];
    std::map<int, int> det;  // frame -> det_index
    for (const TrackletStep& st : q.steps(s.entity)) det[st.frame] = st.det_index;
    ASSERT_TRUE(det.count(s.last_input_frame) && det[s.last_input_frame] >= 0);
    ASSERT_TRUE(det.count(s.target_frame) && det[s.target_frame] >= 0);
    EXPECT_LE(s.target_frame, q.num_frames());
    EXPECT_GE(s.first_input_frame, 1);
    EXPECT_GE(s.input_length(), 3);
    EXPECT_LE(s.input_length(), 8);
    EXPECT_GE(s.horizon_frames(), 1);
    EXPECT_LE(s.horizon_frames(), 5);
    int in_window = 0;
    for (int f = s.first_input_frame; f <= s.last_input_frame; ++f) in_window += det.count(f) && det[f] >= 0;
    EXPECT_GE(in_window, 2);
  }
}

// --- The command ------------------------------------------------------------------------------

TEST(TrackletDatasetCommand, BadOptionsExitTwoNamingTheOptionAndATinyRunWritesTheDataset) {
  const std::string dir = testing::FreshDir("tracklets_cmd");
  struct Case {
    std::string args, option;
  };
  for (const Case& c : std::vector<Case>{{"--sequences 2", "--sequences: 2"},
                                         {"--frames 8", "--frames: 8"},
                                         {"--width 10", "--width: 10"},
                                         {"--test-fraction 0.9", "--test-fraction: 0.9"},
                                         {"--validation-fraction -1", "--validation-fraction: -1"},
                                         {"--assets /nonexistent", "--assets"}}) {
    const auto r = skytrack::testing::RunSkytrack(
        "dataset tracklets --out '" + dir + "/d' " + c.args, dir);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.option), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir + "/d/manifest.json"));
  const auto r = skytrack::testing::RunSkytrack(
      "dataset tracklets --out '" + dir + "/d' --sequences 3 --frames 16 --width 96 --height 72", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 sequences"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("dataset: 3/3 sequences (100 %)"), std::string::npos) << r.err;
  const TrackletDataset data(dir + "/d");
  EXPECT_EQ(data.SequenceNames(Split::kTrain).size() + data.SequenceNames(Split::kValidation).size() +
                data.SequenceNames(Split::kTest).size(),
            3u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace skytrack::learn
