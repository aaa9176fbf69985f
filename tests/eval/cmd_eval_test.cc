// `skytrack eval` end to end: the binary's table, JSON, directory mode, and its bad-input errors.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/common/command.h"

namespace {

namespace fs = std::filesystem;

using RunResult = skytrack::testing::CommandResult;
using skytrack::testing::Slurp;

void WriteFile(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

class EvalCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("skytrack_eval_cmd_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  RunResult Run(const std::string& args) { return skytrack::testing::RunSkytrack("eval " + args, dir_); }

  fs::path dir_;
};

const char* kGt =
    "1,1,0,0,10,10,1,1,1\n"
    "2,1,0,0,10,10,1,1,1\n"
    "2,2,100,0,10,10,1,1,1\n";

TEST_F(EvalCommand, ScoresOneSequenceAndWritesJson) {
  WriteFile(dir_ / "seqA" / "gt" / "gt.txt", kGt);
  WriteFile(dir_ / "t.txt", "1,5,0,0,10,10,1,-1,-1,-1\n2,5,0,0,10,10,1,-1,-1,-1\n");
  const auto r = Run("--gt " + (dir_ / "seqA/gt/gt.txt").string() + " --tracks " +
                     (dir_ / "t.txt").string() + " --json " + (dir_ / "m.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("seqA"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("HOTA"), std::string::npos);
  const auto j = nlohmann::json::parse(Slurp(dir_ / "m.json"));
  EXPECT_EQ(j["sequence"], "seqA");
  EXPECT_EQ(j["TP"], 2);
  EXPECT_EQ(j["FN"], 1);
  EXPECT_EQ(j["IDTP"], 2);
  EXPECT_NEAR(j["MOTA"].get<double>(), 2.0 / 3.0, 1e-15);
  EXPECT_EQ(j["EAO_curve_oUID"].size(), 2u);
}

TEST_F(EvalCommand, EmptyTrackerFileIsAllMisses) {
  WriteFile(dir_ / "gt.txt", kGt);
  WriteFile(dir_ / "empty.txt", "");
  const auto r = Run("--gt " + (dir_ / "gt.txt").string() + " --tracks " + (dir_ / "empty.txt").string() +
                     " --json " + (dir_ / "m.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(dir_ / "m.json"));
  EXPECT_EQ(j["FN"], 3);
  EXPECT_EQ(j["TP"], 0);
  EXPECT_EQ(j["ML"], 2);
  EXPECT_EQ(j["HOTA"].get<double>(), 0.0);
}

TEST_F(EvalCommand, DirectoriesGiveARowPerSequenceAndOverall) {
  WriteFile(dir_ / "gt" / "s1" / "gt" / "gt.txt", kGt);
  WriteFile(dir_ / "gt" / "s2" / "gt" / "gt.txt", "1,1,0,0,10,10,1,1,1\n");
  WriteFile(dir_ / "tr" / "s1.txt", "1,5,0,0,10,10\n2,5,0,0,10,10\n2,6,100,0,10,10\n");
  WriteFile(dir_ / "tr" / "s2.txt", "1,5,50,0,10,10\n");
  const auto r = Run("--gt-dir " + (dir_ / "gt").string() + " --tracks-dir " + (dir_ / "tr").string() +
                     " --json " + (dir_ / "all.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("s1"), std::string::npos);
  EXPECT_NE(r.out.find("s2"), std::string::npos);
  EXPECT_NE(r.out.find("OVERALL"), std::string::npos);
  const auto j = nlohmann::json::parse(Slurp(dir_ / "all.json"));
  EXPECT_EQ(j["sequences"]["s1"]["TP"], 3);
  EXPECT_EQ(j["sequences"]["s2"]["FP"], 1);
  EXPECT_EQ(j["OVERALL"]["TP"], 3);
  EXPECT_EQ(j["OVERALL"]["FN"], 1);
  EXPECT_EQ(j["OVERALL"]["FP"], 1);
}

TEST_F(EvalCommand, MissingTrackerFileInDirectoryModeIsBadInput) {
  WriteFile(dir_ / "gt" / "s1" / "gt" / "gt.txt", kGt);
  fs::create_directories(dir_ / "tr");
  const auto r = Run("--gt-dir " + (dir_ / "gt").string() + " --tracks-dir " + (dir_ / "tr").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("s1.txt: error: no tracker file for sequence s1"), std::string::npos) << r.err;
}

struct BadTracks {
  const char* text;
  const char* message;  // expected on stderr after "<file>:"
};

TEST_F(EvalCommand, MalformedTrackerFilesAreErrorsNamingFileAndLine) {
  WriteFile(dir_ / "gt.txt", kGt);
  const BadTracks cases[] = {
      {"1,5,0,0,10,10\n2,5,0,0,nan,10\n", ":2: error: w: nan: must be finite"},
      {"1,5,0,0,-3,10\n", ":1: error: w: -3: width must be >= 0"},
      {"1,5,0,0,10,10\n\n3,5,0,zero,10,10\n", ":3: error: y: zero: must be a number"},
      {"1,5,0,0\n", ":1: error: columns: 4: expected 6 to 10 comma-separated columns"},
  };
  for (const auto& c : cases) {
    WriteFile(dir_ / "bad.txt", c.text);
    const auto r = Run("--gt " + (dir_ / "gt.txt").string() + " --tracks " + (dir_ / "bad.txt").string());
    EXPECT_EQ(r.exit_code, 2) << c.text;
    EXPECT_NE(r.err.find((dir_ / "bad.txt").string() + c.message), std::string::npos)
        << "stderr: " << r.err << " expected: " << c.message;
    EXPECT_TRUE(r.out.empty()) << "no partial table on bad input";
  }
}

TEST_F(EvalCommand, MalformedGroundTruthIsAnErrorNamingFileAndLine) {
  WriteFile(dir_ / "gt.txt", "1,1,0,0,10,10,1,1,1\n1,2,0,0,10,-1,1,1,1\n");
  WriteFile(dir_ / "t.txt", "");
  const auto r = Run("--gt " + (dir_ / "gt.txt").string() + " --tracks " + (dir_ / "t.txt").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find((dir_ / "gt.txt").string() + ":2: error: h: -1: height must be >= 0"),
            std::string::npos)
      << r.err;
}

TEST_F(EvalCommand, NeedsOneCompleteInputMode) {
  EXPECT_EQ(Run("--gt x.txt").exit_code, 2);
  EXPECT_EQ(Run("--gt x.txt --tracks y.txt --gt-dir d").exit_code, 2);
  const auto r = Run("--gt " + (dir_ / "absent.txt").string() + " --tracks " + (dir_ / "absent2.txt").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("absent.txt: error: cannot open file for reading"), std::string::npos) << r.err;
}

TEST_F(EvalCommand, AFolderGivenAsGtOrTracksIsBadInputNamingIt) {
  WriteFile(dir_ / "gt.txt", kGt);
  fs::create_directories(dir_ / "folder");
  const auto t = Run("--gt " + (dir_ / "gt.txt").string() + " --tracks " + (dir_ / "folder").string());
  EXPECT_EQ(t.exit_code, 2);
  EXPECT_NE(t.err.find((dir_ / "folder").string() + ": error: cannot read: is a directory"),
            std::string::npos)
      << t.err;
  const auto g = Run("--gt " + (dir_ / "folder").string() + " --tracks " + (dir_ / "gt.txt").string());
  EXPECT_EQ(g.exit_code, 2);
  EXPECT_NE(g.err.find("is a directory"), std::string::npos) << g.err;
}

TEST_F(EvalCommand, ACutTrackerFileIsBadInputNotAShorterFile) {
  WriteFile(dir_ / "gt.txt", kGt);
  WriteFile(dir_ / "cut.txt", "1,1,0,0,10,10,1,-1,-1,-1\n2,1,0,0,10");
  const auto r = Run("--gt " + (dir_ / "gt.txt").string() + " --tracks " + (dir_ / "cut.txt").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cut.txt:2: error: line: last line has no newline"), std::string::npos) << r.err;
}

TEST_F(EvalCommand, AFailedJsonWriteIsBadInputNamingTheFile) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  WriteFile(dir_ / "gt.txt", kGt);
  const auto r = Run("--gt " + (dir_ / "gt.txt").string() + " --tracks " + (dir_ / "gt.txt").string() +
                     " --json /dev/full");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/dev/full: error: cannot write: No space left on device"), std::string::npos)
      << r.err;
}

// The table's numbers, without the sequence names (taken from the paths) and the column widths.
std::string Numbers(const std::string& table) {
  std::istringstream in(table);
  std::string out, line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string w;
    words >> w;  // the sequence name
    while (words >> w) out += w + " ";
    out += "\n";
  }
  return out;
}

// A named FIFO as --gt or --tracks used to block the command forever: exit 2 at once naming it
// (`timeout` turns a regression into a failure). A pipe given as /dev/stdin (or <(...)) is read.
TEST_F(EvalCommand, ANamedFifoIsRefusedAtOnceAndAPipeIsRead) {
  WriteFile(dir_ / "gt.txt", kGt);
  const fs::path fifo = dir_ / "fifo.txt";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string rule =
      ": error: cannot read: is a FIFO (named pipe), not a regular file (a pipe is read only when "
      "given as <(...) or /dev/stdin)\n";
  const std::string gt = (dir_ / "gt.txt").string();
  for (const std::string& args : {"eval --gt " + fifo.string() + " --tracks " + gt,
                                  "eval --gt " + gt + " --tracks " + fifo.string(),
                                  "eval --gt " + gt + " --tracks " + gt + " --events " + fifo.string()}) {
    const auto r = skytrack::testing::RunSkytrack(args, dir_, "timeout 20 ");
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.err, fifo.string() + rule) << args;
  }
  const auto file = Run("--gt " + gt + " --tracks " + gt);
  ASSERT_EQ(file.exit_code, 0) << file.err;
  const auto pipe = skytrack::testing::RunSkytrack("eval --gt /dev/stdin --tracks " + gt, dir_,
                                                   "cat '" + gt + "' | timeout 20 ");
  ASSERT_EQ(pipe.exit_code, 0) << pipe.err;
  EXPECT_EQ(Numbers(pipe.out), Numbers(file.out));
  EXPECT_NE(pipe.out.find("100.000"), std::string::npos) << pipe.out;
  const auto device = Run("--gt /dev/zero --tracks " + gt);
  EXPECT_EQ(device.exit_code, 2);
  EXPECT_EQ(device.err, "/dev/zero: error: cannot read: is a character device, not a regular file\n");
}

// A UTF-8 byte order mark at the start of gt.txt or a tracker file is dropped, as in scenarios.
TEST_F(EvalCommand, AByteOrderMarkIsAcceptedInGroundTruthAndTracks) {
  WriteFile(dir_ / "gt.txt", kGt);
  WriteFile(dir_ / "bom.txt", std::string("\xEF\xBB\xBF") + kGt);
  const auto plain = Run("--gt " + (dir_ / "gt.txt").string() + " --tracks " + (dir_ / "gt.txt").string());
  const auto bom = Run("--gt " + (dir_ / "bom.txt").string() + " --tracks " + (dir_ / "bom.txt").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  ASSERT_EQ(bom.exit_code, 0) << bom.err;
  EXPECT_EQ(Numbers(bom.out), Numbers(plain.out));
  EXPECT_NE(bom.out.find("100.000"), std::string::npos) << bom.out;
}

// A table that cannot be written is lost output: exit 2, standard output named `stdout` (as
// `track --out -` names it).
TEST_F(EvalCommand, AFailedWriteOfTheTableNamesStdout) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  WriteFile(dir_ / "gt.txt", kGt);
  const std::string gt = (dir_ / "gt.txt").string();
  const std::string cmd = std::string("'") + SKYTRACK_BINARY + "' eval --gt " + gt + " --tracks " + gt +
                          " >/dev/full 2>'" + (dir_ / "e.txt").string() + "'";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_EQ(Slurp(dir_ / "e.txt"),
            "stdout: error: cannot write: write failed (disk full or closed output?)\n");
}

// One pedestrian in frames 1-10, tracked as 7 except in a detection gap (frames 4-6).
void WriteGapCase(const fs::path& dir, const std::string& event_rows) {
  std::string gt, tr;
  for (int f = 1; f <= 10; ++f) {
    gt += std::to_string(f) + ",1,0,0,10,10,1,1,1\n";
    if (f < 4 || f > 6) tr += std::to_string(f) + ",7,0,0,10,10,1,1,-1,-1\n";
  }
  WriteFile(dir / "seq" / "gt" / "gt.txt", gt);
  WriteFile(dir / "t.txt", tr);
  WriteFile(dir / "seq" / "events.csv", "kind,first_frame,last_frame,entities,params\n" + event_rows);
}

TEST_F(EvalCommand, EventsAddTheScorecardToTheTablesAndTheJson) {
  WriteGapCase(dir_, "detection_gap,4,6,1,\n");
  const auto r = Run("--gt " + (dir_ / "seq/gt/gt.txt").string() + " --tracks " + (dir_ / "t.txt").string() +
                     " --events " + (dir_ / "seq/events.csv").string() + " --event-look-ahead 5 --json " +
                     (dir_ / "m.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("per-event scorecard (look-back 10, look-ahead 5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("seq/pedestrian"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(Slurp(dir_ / "m.json"));
  EXPECT_EQ(j["TP"], 7);  // the combined score as without --events
  EXPECT_EQ(j["per_class"]["classes"]["pedestrian"]["TP"], 7);
  const auto& card = j["scorecard"];
  EXPECT_EQ(card["look_ahead_frames"], 5);
  ASSERT_EQ(card["events"].size(), 1u);
  const auto& o = card["events"][0]["outcomes"][0];
  EXPECT_EQ(o["gt_id"], 1);
  EXPECT_EQ(o["outcome"], "kept");
  EXPECT_EQ(o["before_frame"], 3);
  EXPECT_EQ(o["after_frame"], 7);
  EXPECT_EQ(o["after_track"], 7);
  EXPECT_EQ(card["by_kind"]["detection_gap"]["kept_rate"], 1.0);
  EXPECT_EQ(card["bins"][0]["param"], "duration_frames");
}

TEST_F(EvalCommand, EventsNeedOneSequenceAndAValidFile) {
  WriteGapCase(dir_, "detection_gap,6,4,1,\n");  // first after last
  const std::string one = "--gt " + (dir_ / "seq/gt/gt.txt").string() + " --tracks " + (dir_ / "t.txt").string();
  const auto bad = Run(one + " --events " + (dir_ / "seq/events.csv").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("events.csv:2"), std::string::npos) << bad.err;
  EXPECT_TRUE(bad.out.empty()) << bad.out;
  const auto missing = Run(one + " --events " + (dir_ / "nope.csv").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("nope.csv"), std::string::npos) << missing.err;
  const auto window = Run(one + " --events " + (dir_ / "seq/events.csv").string() + " --event-look-back -1");
  EXPECT_EQ(window.exit_code, 2);
  fs::create_directories(dir_ / "tr");
  fs::copy_file(dir_ / "t.txt", dir_ / "tr" / "seq.txt");
  const auto multi = Run("--gt-dir " + dir_.string() + " --tracks-dir " + (dir_ / "tr").string() +
                         " --events " + (dir_ / "seq/events.csv").string());
  EXPECT_EQ(multi.exit_code, 2);
  EXPECT_NE(multi.err.find("--events scores one sequence"), std::string::npos) << multi.err;
}

TEST_F(EvalCommand, TracksWithoutAClassAreScoredCombinedOnlyAndSaySo) {
  WriteFile(dir_ / "gt.txt", kGt);
  WriteFile(dir_ / "t.txt", "1,5,0,0,10,10,1,-1,-1,-1\n");
  const auto r = Run("--gt " + (dir_ / "gt.txt").string() + " --tracks " + (dir_ / "t.txt").string() +
                     " --json " + (dir_ / "m.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("per class: not scored: the tracker rows carry no class"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(Slurp(dir_ / "m.json"));
  EXPECT_EQ(j["per_class"]["tracks_have_classes"], false);
  EXPECT_TRUE(j["per_class"]["classes"].empty());
  EXPECT_FALSE(j.contains("scorecard"));
}

TEST_F(EvalCommand, ReferenceSequencesThroughTheCommand) {
  const fs::path ref = fs::path(SKYTRACK_SOURCE_DIR) / "tests" / "eval" / "data" / "mot_reference";
  for (const char* s : {"TUD-Campus", "TUD-Stadtmitte"}) {
    fs::create_directories(dir_ / "gt" / s / "gt");
    fs::copy_file(ref / s / "gt.txt", dir_ / "gt" / s / "gt" / "gt.txt");
    fs::create_directories(dir_ / "tr");
    fs::copy_file(ref / s / "test.txt", dir_ / "tr" / (std::string(s) + ".txt"));
  }
  const auto r = Run("--gt-dir " + (dir_ / "gt").string() + " --tracks-dir " + (dir_ / "tr").string() +
                     " --json " + (dir_ / "all.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(Slurp(dir_ / "all.json"));
  // EXPECTED.md, OVERALL column; JSON carries full double precision.
  EXPECT_NEAR(j["OVERALL"]["HOTA"].get<double>(), 0.3999570912884786, 1e-9 * 0.4);
  EXPECT_NEAR(j["OVERALL"]["IDF1"].get<double>(), 0.6242960579243765, 1e-9 * 0.62);
  EXPECT_EQ(j["OVERALL"]["IDSW"], 14);
  EXPECT_NEAR(j["sequences"]["TUD-Campus"]["MOTA"].get<double>(), 0.5264623955431755, 1e-9 * 0.53);
}

}  // namespace
