// `skytrack track`: the command a user runs (output file, stdout, exit codes, messages).
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include "core/mot_io.h"
#include "test_sequence_util.h"

namespace skytrack::tracker {
namespace {

using testing::Det;
using testing::FreshDir;
using testing::WriteSequence;
namespace fs = std::filesystem;

struct Result {
  int rc = -1;
  std::string out, err;
};

Result RunSkytrack(const std::string& args, const fs::path& scratch) {
  const fs::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string cmd = std::string(SKYTRACK_BINARY) + " " + args + " >" + out.string() +
                          " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  Result r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::stringstream so, se;
  so << std::ifstream(out).rdbuf();
  se << std::ifstream(err).rdbuf();
  r.out = so.str();
  r.err = se.str();
  return r;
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
  ASSERT_EQ(r.rc, 0) << r.err;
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
  ASSERT_EQ(r.rc, 0) << r.err;
  std::istringstream in(r.out);
  EXPECT_GE(ParseTracks(in, "stdout").size(), 50u);
  EXPECT_NE(r.err.find("ssd_no_chip"), std::string::npos) << r.err;  // comparator counters
  const fs::path file = root / "sub" / "t.txt";
  const Result r2 = RunSkytrack("track " + seq.string() + " --tracker mht-ekf --out " + file.string(), root);
  ASSERT_EQ(r2.rc, 0) << r2.err;
  EXPECT_GE(ReadTracks(file.string()).size(), 50u);
}

TEST(TrackCommand, GeoEkfWithoutMetadataWarnsOnceAndFallsBack) {
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  const Result r = RunSkytrack("track " + seq.string() + " --tracker mht-geoekf-ssd --out -", root);
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string warning = "warning: mht-geoekf-ssd";
  const size_t at = r.err.find(warning);
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(warning, at + 1), std::string::npos) << "warned more than once";
  EXPECT_NE(r.err.find("geoekf_fallback_pixel: 1"), std::string::npos) << r.err;
}

TEST(TrackCommand, BadInputExitsTwoWithAMessage) {
  const fs::path root = FreshDir();
  const fs::path seq = TwoTargetSequence(root);
  const Result unknown = RunSkytrack("track " + seq.string() + " --tracker mht-fancy", root);
  EXPECT_EQ(unknown.rc, 2);
  EXPECT_NE(unknown.err.find("mht-fancy"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("greedy-ekf, mht-ekf, mht-ekf-ssd, mht-geoekf-ssd"),
            std::string::npos)
      << unknown.err;
  fs::remove(seq / "det" / "det.txt");
  const Result missing = RunSkytrack("track " + seq.string() + " --tracker greedy-ekf", root);
  EXPECT_EQ(missing.rc, 2);
  EXPECT_NE(missing.err.find("det.txt"), std::string::npos) << missing.err;
  const Result no_tracker = RunSkytrack("track " + seq.string(), root);
  EXPECT_EQ(no_tracker.rc, 2);
}

}  // namespace
}  // namespace skytrack::tracker
