// `skytrack track`: the command a user runs (output file, stdout, exit codes, messages).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <sys/stat.h>
#include <sys/wait.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/mot_io.h"
#include "tests/common/command.h"
#include "test_sequence_util.h"

namespace skytrack::tracker {
namespace {

using testing::Det;
using testing::FreshDir;
using testing::WriteSequence;
using testing::WriteText;
namespace fs = std::filesystem;

using Result = skytrack::testing::CommandResult;

Result RunSkytrack(const std::string& args, const fs::path& scratch) {
  return skytrack::testing::RunSkytrack(args, scratch);
}

fs::path TwoTargetSequence(const fs::path& dir) {
  std::vector<Detection> d;
  for (int f = 1; f <= 30; ++f) {
    d.push_back(Det(f, 100 + 2.0 * f, 100));
    d.push_back(Det(f, 400 - 2.0 * f, 300));
  }
  return WriteSequence(dir / "seq", 30, d);
}

TEST(TrackCommand, WritesTracksToTheDefaultFileAndCountersToStderr) {
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  const Result r = RunSkytrack("track " + seq.string() + " --tracker greedy-ekf", root);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path out = seq / "tracks" / "greedy-ekf.txt";
  ASSERT_TRUE(fs::exists(out)) << r.err;
  const auto rows = ReadTracks(out.string());
  std::set<int> ids;
  for (const auto& t : rows) ids.insert(t.id);
  EXPECT_EQ(ids.size(), 2u);
  EXPECT_EQ(rows.size(), 60u);
  EXPECT_NE(r.err.find("tracks_output: 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frames/s"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(TrackCommand, OutDashWritesToStdoutAndOutFileIsHonoured) {
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  const Result r = RunSkytrack("track " + seq.string() + " --tracker mht-ekf-ssd --out -", root);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  EXPECT_GE(ParseTracks(in, "stdout").size(), 50u);
  EXPECT_NE(r.err.find("ssd_no_chip"), std::string::npos) << r.err;  // comparator counters
  const fs::path file = root / "sub" / "t.txt";
  const Result r2 = RunSkytrack("track " + seq.string() + " --tracker mht-ekf --out " + file.string(), root);
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_GE(ReadTracks(file.string()).size(), 50u);
}

TEST(TrackCommand, GeoEkfWithoutMetadataWarnsOnceAndFallsBack) {
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  const Result r = RunSkytrack("track " + seq.string() + " --tracker mht-geoekf-ssd --out -", root);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string warning = "warning: mht-geoekf-ssd";
  const size_t at = r.err.find(warning);
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(warning, at + 1), std::string::npos) << "warned more than once";
  EXPECT_NE(r.err.find("geo_ekf_fallback_pixel: 1"), std::string::npos) << r.err;
}

TEST(TrackCommand, BadInputExitsTwoWithAMessage) {
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  const Result unknown = RunSkytrack("track " + seq.string() + " --tracker mht-fancy", root);
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("mht-fancy"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("greedy-ekf, mht-ekf, mht-ekf-ssd, mht-geoekf-ssd"),
            std::string::npos)
      << unknown.err;
  fs::remove(seq / "det" / "det.txt");
  const Result missing = RunSkytrack("track " + seq.string() + " --tracker greedy-ekf", root);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("det.txt"), std::string::npos) << missing.err;
  const Result no_tracker = RunSkytrack("track " + seq.string(), root);
  EXPECT_EQ(no_tracker.exit_code, 2);
}


TEST(TrackCommand, AFailedWriteOfTheTracksIsAnErrorNamingTheFile) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  const Result file = RunSkytrack("track " + seq.string() + " --tracker greedy-ekf --out /dev/full", root);
  EXPECT_EQ(file.exit_code, 2);
  EXPECT_NE(file.err.find("/dev/full: error: cannot write: No space left on device"), std::string::npos)
      << file.err;
  // Standard output on a full device: the rows are lost, so it is a failure too.
  const std::string cmd = std::string(SKYTRACK_BINARY) + " track " + seq.string() +
                          " --tracker greedy-ekf --out - >/dev/full 2>" + (root / "e.txt").string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::stringstream se;
  se << std::ifstream(root / "e.txt").rdbuf();
  EXPECT_NE(se.str().find("stdout: error: cannot write"), std::string::npos) << se.str();
}

TEST(TrackCommand, AnImpossibleSeqLengthIsExitTwoNamingFileKeyValueAndRule) {
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  WriteText(seq / "seqinfo.ini",
            "[Sequence]\nname=t\nframeRate=30\nseqLength=2000000000\nimWidth=640\nimHeight=480\n");
  const Result r = RunSkytrack("track " + seq.string() + " --tracker greedy-ekf", root);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find((seq / "seqinfo.ini").string() +
                       ":4: error: seqLength: 2000000000: must be an integer in [0, 1000000]"),
            std::string::npos)
      << r.err;
}

TEST(TrackCommand, FoldersAndFilesInTheWrongPlaceAreExitTwo) {
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  WriteText(seq / "img1", "not a folder\n");
  const Result img = RunSkytrack("track " + seq.string() + " --tracker mht-ekf-ssd", root);
  EXPECT_EQ(img.exit_code, 2);
  EXPECT_NE(img.err.find((seq / "img1").string() + ": error: imDir of seqinfo.ini names a file"),
            std::string::npos)
      << img.err;
  fs::remove(seq / "img1");
  fs::remove(seq / "det" / "det.txt");
  fs::create_directories(seq / "det" / "det.txt");
  const Result det = RunSkytrack("track " + seq.string() + " --tracker greedy-ekf", root);
  EXPECT_EQ(det.exit_code, 2);
  EXPECT_NE(det.err.find("det.txt: error: cannot read: is a directory"), std::string::npos) << det.err;
}

// Gives the sequence JPEG frame images: img1/000001.jpg ... 000030.jpg, each `img`.
void WriteFrameImages(const fs::path& seq, const cv::Mat& img) {
  SequenceInfo info = ReadSequenceInfo((seq / "seqinfo.ini").string());
  info.image_ext = ".jpg";
  WriteSequenceInfo((seq / "seqinfo.ini").string(), info);
  fs::create_directories(seq / "img1");
  for (int f = 1; f <= 30; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.jpg", f);
    ASSERT_TRUE(cv::imwrite((seq / "img1" / name).string(), img));
  }
}

// The hostile inputs of issue 23: each is exit 2 naming the file, at once (a FIFO without a
// writer used to block the command forever; `timeout` turns a regression into a failure).
TEST(TrackCommand, AFolderOrAFifoInAFilesPlaceIsExitTwoAtOnce) {
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  WriteFrameImages(seq, cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 120, 150)));
  fs::remove(seq / "img1" / "000004.jpg");
  fs::create_directories(seq / "img1" / "000004.jpg");  // a folder in the frame image's place
  const std::string track = "track " + seq.string() + " --tracker mht-ekf-ssd --out -";
  const Result folder = RunSkytrack(track, root);
  EXPECT_EQ(folder.exit_code, 2);
  EXPECT_EQ(folder.out, "");
  EXPECT_EQ(folder.err, (seq / "img1" / "000004.jpg").string() +
                            ": error: cannot read: is a directory (expected a file)\n");
  fs::remove_all(seq / "img1");
  const std::string fifo_rule =
      ": error: cannot read: is a FIFO (named pipe), not a regular file (a pipe is read only when "
      "given as <(...) or /dev/stdin)\n";
  for (const fs::path& file : {seq / "det" / "det.txt", seq / "seqinfo.ini"}) {
    const fs::path saved = root / "saved";
    fs::rename(file, saved);
    ASSERT_EQ(::mkfifo(file.c_str(), 0600), 0);
    const Result r = skytrack::testing::RunSkytrack(track, root, "timeout 20 ");
    EXPECT_EQ(r.exit_code, 2) << file;
    EXPECT_EQ(r.err, file.string() + fifo_rule);
    fs::remove(file);
    fs::rename(saved, file);
  }
}

// A metadata.csv value outside its physical range is exit 2 naming file, line, column, value and
// range (it used to be tracked with the camera put somewhere impossible).
TEST(TrackCommand, AMetadataValueOutOfItsRangeIsExitTwo) {
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  std::vector<FrameMetadata> rows(30);
  for (int f = 1; f <= 30; ++f) {
    FrameMetadata& m = rows[size_t(f - 1)];
    m.frame = f;
    m.sensor_latitude_deg = 51.07;
    m.sensor_true_altitude_m = 320;
    m.sensor_hfov_deg = 10;
    m.sensor_vfov_deg = 7.5;
    m.sensor_relative_elevation_deg = -30;
    m.slant_range_m = 640;
  }
  rows[6].sensor_latitude_deg = 1e308;
  WriteMetadata((seq / "metadata.csv").string(), rows);
  const Result r = RunSkytrack("track " + seq.string() + " --tracker mht-geoekf-ssd --out -", root);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, (seq / "metadata.csv").string() +
                       ":8: error: sensor_latitude_deg: 1e+308: must be in [-90, 90] (degrees of "
                       "latitude, WGS-84)\n");
}

TEST(TrackCommand, ACutFrameImageIsAWarningAndACounter) {
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  cv::Mat img(480, 640, CV_8UC3);
  cv::randu(img, 0, 255);
  WriteFrameImages(seq, img);
  fs::resize_file(seq / "img1" / "000007.jpg", fs::file_size(seq / "img1" / "000007.jpg") / 3);
  const Result r = RunSkytrack("track " + seq.string() + " --tracker mht-ekf-ssd --out -", root);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + (seq / "img1" / "000007.jpg").string() +
                       ": JPEG has no end marker"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("frames_unreadable_image: 1\n"), std::string::npos) << r.err;
}

TEST(TrackCommand, ATrackerFileSetsWhatSetWouldAndSetOverridesIt) {
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  WriteText(root / "opts.yaml", "mht:\n  n_scan: 5\nfuser:\n  visual_weight: 0.3\n");
  const Result file = RunSkytrack("track " + seq.string() + " --tracker mht-ekf-ssd --tracker-file " +
                                      (root / "opts.yaml").string() + " --out -", root);
  ASSERT_EQ(file.exit_code, 0) << file.err;
  const Result set = RunSkytrack("track " + seq.string() +
                                     " --tracker mht-ekf-ssd --set mht.n_scan=5 --set fuser.visual_weight=0.3 --out -",
                                 root);
  ASSERT_EQ(set.exit_code, 0) << set.err;
  EXPECT_FALSE(file.out.empty());
  EXPECT_EQ(file.out, set.out);
  // greedy.min_hits=31 in the file (nothing confirmed in 30 frames), overridden by --set.
  WriteText(root / "greedy.yaml", "greedy:\n  min_hits: 31\n");
  const Result none = RunSkytrack("track " + seq.string() + " --tracker greedy-ekf --tracker-file " +
                                      (root / "greedy.yaml").string() + " --out -", root);
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_TRUE(none.out.empty());
  const Result back = RunSkytrack("track " + seq.string() + " --tracker greedy-ekf --tracker-file " +
                                      (root / "greedy.yaml").string() + " --set greedy.min_hits=3 --out -",
                                  root);
  ASSERT_EQ(back.exit_code, 0) << back.err;
  EXPECT_FALSE(back.out.empty());
  // A bad value is exit 2 at its place in the file, and nothing is written.
  WriteText(root / "bad.yaml", "# options\nmht:\n  n_scan: 99\n");
  const Result bad = RunSkytrack("track " + seq.string() + " --tracker mht-ekf --tracker-file " +
                                     (root / "bad.yaml").string() + " --out " + (root / "never.txt").string(),
                                 root);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find((root / "bad.yaml").string() + ":3:11: error: mht.n_scan: 99: must be in [0, 15]"),
            std::string::npos)
      << bad.err;
  EXPECT_FALSE(fs::exists(root / "never.txt"));
  WriteText(root / "comma.yaml", ",\n");
  const Result comma = RunSkytrack("track " + seq.string() + " --tracker mht-ekf --tracker-file " +
                                       (root / "comma.yaml").string() + " --out -", root);
  EXPECT_EQ(comma.exit_code, 2);
  EXPECT_NE(comma.err.find((root / "comma.yaml").string() + ":1:1: error: invalid YAML"), std::string::npos)
      << comma.err;
}

TEST(TrackCommand, SetOptionsChangeTheTrackerAndBadOnesExitTwo) {
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  // A track needs more detections than the 30 frames hold: nothing is output.
  const Result none = RunSkytrack("track " + seq.string() +
                                      " --tracker greedy-ekf --set greedy.min_hits=31 --out -", root);
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_TRUE(none.out.empty()) << none.out;
  const Result two = RunSkytrack("track " + seq.string() +
                                     " --tracker mht-ekf-ssd --set mht.n_scan=5 --set fuser.visual_weight=0.3 --out -",
                                 root);
  ASSERT_EQ(two.exit_code, 0) << two.err;
  std::istringstream in(two.out);
  std::set<int> ids;
  for (const auto& t : ParseTracks(in, "stdout")) ids.insert(t.id);
  EXPECT_EQ(ids.size(), 2u);
  const struct {
    const char* args;
    const char* message;
  } bad[] = {
      {"--tracker mht-ekf-ssd --set mht.n_scan=99", "--set: error: mht.n_scan: 99: must be in [0, 15]"},
      {"--tracker mht-ekf --set mht.n_scan=many", "--set: error: mht.n_scan: many: must be an integer"},
      {"--tracker mht-ekf --set mht.scan=3", "--set: error: mht.scan: 3: unknown option of mht"},
      {"--tracker mht-ekf --set fuser.visual_weight=0.3",
       "--set: error: fuser.visual_weight: 0.3: configuration mht-ekf has no part fuser"},
      {"--tracker mht-ekf --set n_scan", "--set: error: n_scan: must be PART.KEY=VALUE"},
      {"--tracker mht-ekf --models /does/not/exist", "--models: error: /does/not/exist: not a directory"},
  };
  for (const auto& b : bad) {
    const Result r = RunSkytrack("track " + seq.string() + " " + b.args + " --out " +
                                     (root / "never.txt").string(), root);
    EXPECT_EQ(r.exit_code, 2) << b.args;
    EXPECT_NE(r.err.find(b.message), std::string::npos) << b.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(root / "never.txt")) << b.args;
  }
}

TEST(TrackCommand, RunRefusesABadSetBeforeSimulating) {
  const fs::path root = FreshDir();
  const std::string scenario = std::string(SKYTRACK_SCENARIOS_DIR) + "/three_walkers_field.yaml";
  const Result r = RunSkytrack("run " + scenario + " --trackers greedy-ekf,mht-ekf --set mht.n_scan=16 --out " +
                                   (root / "run").string(), root);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--set: error: mht.n_scan: 16: must be in [0, 15]"), std::string::npos) << r.err;
  const Result unused = RunSkytrack("run " + scenario + " --trackers greedy-ekf --set mht.n_scan=2 --out " +
                                        (root / "run").string(), root);
  EXPECT_EQ(unused.exit_code, 2);
  EXPECT_NE(unused.err.find("no configuration of this run has part mht"), std::string::npos) << unused.err;
  EXPECT_FALSE(fs::exists(root / "run" / "sequence"));
}

// docs/trackers.md ends with the output of `skytrack trackers` (every configuration, part and
// option with type, default and range), so the page cannot drift from the tables.
TEST(TrackCommand, TrackersListsEveryOptionAsDocumented) {
  const fs::path root = FreshDir();
  const Result r = RunSkytrack("trackers", root);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* s : {"`mht-geoekf-ssd` | mht | geo-ekf | ssd", "`mht.n_scan` | integer | 3 | [0, 15]",
                        "`pixel-ekf.gate_probability` | number | 0.99 | [0.5, 0.999999]",
                        "`fuser.visual_weight` | number | 0.5 | [0, 1]"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  std::stringstream doc;
  doc << std::ifstream(fs::path(SKYTRACK_SOURCE_DIR) / "docs" / "trackers.md").rdbuf();
  const std::string text = doc.str();
  ASSERT_GE(text.size(), r.out.size());
  EXPECT_EQ(text.substr(text.size() - r.out.size()), r.out)
      << "docs/trackers.md must end with the output of `skytrack trackers`";
}

}  // namespace
}  // namespace skytrack::tracker
