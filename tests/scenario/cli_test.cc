// skytrack validate: the resolved scenario on stdout and exit 0; bad input exit 2 with the
// FILE:LINE:COL message on stderr.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/common/command.h"

namespace {

namespace fs = std::filesystem;

using Result = skytrack::testing::CommandResult;
using skytrack::testing::RunSkytrack;
using skytrack::testing::Slurp;

class ValidateCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "skytrack_validate_XXXXXX").string();
    dir_ = mkdtemp(tmpl.data());
    fs::create_directories(dir_ / "scenes");
    std::ofstream(dir_ / "scenes" / "person.gltf") << "{}";
    fs::create_directories(dir_ / "scenarios");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / "scenarios" / name;
    std::ofstream(p) << text;
    return p;
  }
  fs::path dir_;
};

// Inputs that made the yaml-cpp reader loop forever or run for seconds, and the kinds of text a
// fuzzer throws at a parser: each is exit 2 with FILE:LINE:COL on stderr, promptly.
struct Hostile {
  const char* name;
  std::string text;
  std::string message;  // what follows "FILE:" on stderr
};

std::vector<Hostile> HostileInputs() {
  std::string laughs = "a: &a [x, x, x, x, x, x, x, x, x]\n";
  for (char c = 'b'; c <= 'j'; ++c)
    laughs += std::string(1, c) + ": &" + c + " [*" + static_cast<char>(c - 1) + ", *" +
              static_cast<char>(c - 1) + ", *" + static_cast<char>(c - 1) + "]\n";
  std::string deep_path;
  for (int i = 0; i < 64; ++i) deep_path += "[0]";
  return {
      {"leading_comma", ",\n",
       "1:1: error: invalid YAML: did not find expected node content while parsing a block node"},
      {"double_comma_in_flow", "origin: {latitude_deg: 51.5, longitude_deg: -1.25}\n"
                               "entities: [{id: a, waypoints: [{position_m: [0,, 0]}]}]\n",
       "2:48: error: invalid YAML: did not find expected node content while parsing a flow node"},
      {"deep_flow_nesting", std::string(1 << 19, '['),
       "1:65: error: " + deep_path + ": lists and maps nested deeper than 64 levels"},
      {"alias_expansion", laughs, "1:4: error: &a: anchors (&name) are not supported"},
      {"unterminated_quote", "name: \"abc\n", "2:1: error: invalid YAML: illegal EOF in scalar"},
      {"bad_utf8", "name: \xc3\x28\n",
       "1:8: error: invalid YAML: invalid trailing UTF-8 octet (byte 0x28)"},
      {"nul_byte", std::string("name: a\0b\n", 11),
       "1:8: error: invalid YAML: control characters are not allowed (byte 0x00)"},
      {"two_documents", "a: 1\n--- {b: 2}\n",
       "2:5: error: a scenario file holds exactly one YAML document"},
  };
}

TEST_F(ValidateCommand, HostileInputsExitTwoPromptlyWithThePlace) {
  for (const Hostile& h : HostileInputs()) {
    const fs::path in = Write(std::string(h.name) + ".yaml", h.text);
    const auto t0 = std::chrono::steady_clock::now();
    // `timeout` turns a hang into exit 124 rather than a stuck test.
    const Result r = RunSkytrack("validate '" + in.string() + "'", dir_, "timeout 20 ");
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.exit_code, 2) << h.name;
    EXPECT_EQ(r.err, in.string() + ":" + h.message + "\n") << h.name;
    // The whole run (start-up included) on a busy test machine; the parse itself is timed on
    // processor time in tests/core/yaml_test.cc.
    EXPECT_LT(s, 5.0) << h.name;
  }
}

TEST_F(ValidateCommand, FileOverOneMebibyteIsRefusedUnread) {
  std::string big = "origin: {latitude_deg: 51.5, longitude_deg: -1.25}\n";
  big += "# " + std::string((1 << 20) - big.size() - 3, 'x') + "\n";
  ASSERT_EQ(big.size(), size_t{1} << 20);
  const fs::path at_limit = Write("limit.yaml", big);
  EXPECT_EQ(RunSkytrack("validate '" + at_limit.string() + "'", dir_).err,
            at_limit.string() + ":1:1: error: entities: missing required key\n");
  const fs::path over = Write("over.yaml", big + "\n");
  const Result r = RunSkytrack("validate '" + over.string() + "'", dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, over.string() +
                       ": error: more than 1048576 bytes: too large for a YAML input file\n");
}

TEST_F(ValidateCommand, PrintsTheResolvedScenarioWhichValidatesToItself) {
  const fs::path in = Write("walk.yaml",
                            "origin: {latitude_deg: 51.5, longitude_deg: -1.25}\n"
                            "entities: [{id: a, waypoints: [{position_m: [0, 0]}]}]\n");
  const Result first = RunSkytrack("validate '" + in.string() + "'", dir_);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_NE(first.out.find("name: \"walk\""), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("assets_dir: \"" + (dir_ / "scenes").string() + "\""),
            std::string::npos)
      << first.out;
  // The printed scenario, saved anywhere, validates again to the same text.
  const fs::path again = dir_ / "walk.yaml";
  std::ofstream(again) << first.out;
  const Result second = RunSkytrack("validate '" + again.string() + "'", dir_);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(second.out, first.out);
}

TEST_F(ValidateCommand, BadInputExitsTwoWithTheMessageOnStderr) {
  const fs::path in = Write("bad.yaml",
                            "origin: {latitude_deg: 51.5, longitude_deg: -1.25}\n"
                            "entities:\n"
                            "  - id: a\n"
                            "    appearance: {height_m: 3.5}\n"
                            "    waypoints: [{position_m: [0, 0]}]\n");
  const Result r = RunSkytrack("validate '" + in.string() + "'", dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, in.string() +
                       ":4:28: error: entities[0].appearance.height_m: 3.5: must be in [1.0, 2.3]\n");
}

// The closed loop's controller options (gimbal.track): a bad one is exit 2 naming the field,
// for validate and for run, before anything is simulated; a bad commands.csv for simulate too.
TEST_F(ValidateCommand, BadControllerOptionsExitTwoNamingTheField) {
  const std::string head =
      "origin: {latitude_deg: 51.5, longitude_deg: -1.25}\n"
      "entities:\n"
      "  - id: a\n"
      "    waypoints: [{position_m: [0, 0]}]\n";
  const fs::path bad = Write("bad_track.yaml", head +
                                                   "gimbal:\n"
                                                   "  mode: track\n"
                                                   "  designate: a\n"
                                                   "  track: {hold_s: 90}\n");
  for (const std::string& cmd : {std::string("validate '") + bad.string() + "'",
                                 "run '" + bad.string() + "' --out '" + (dir_ / "run").string() + "'"}) {
    const Result r = RunSkytrack(cmd, dir_);
    EXPECT_EQ(r.exit_code, 2) << cmd;
    EXPECT_EQ(r.err, bad.string() + ":8:19: error: gimbal.track.hold_s: 90: must be in [0.0, 60.0]\n")
        << cmd;
  }
  EXPECT_FALSE(fs::exists(dir_ / "run" / "closed_loop"));
  const fs::path nobody = Write("nobody.yaml", head + "gimbal: {mode: track, designate: b}\n");
  const Result r = RunSkytrack("validate '" + nobody.string() + "'", dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("gimbal.designate: b: no entity has this id"), std::string::npos) << r.err;
  // Replaying commands needs track mode; a bad row names its line and column.
  const fs::path stare = Write("stare.yaml", head);
  std::ofstream(dir_ / "commands.csv") << "frame,t_s,state,track_id,aim_east_m,aim_north_m,aim_up_m,hfov_deg\n"
                                       << "1,0,locked,1,0,0,0,10\n";
  Result s = RunSkytrack("simulate '" + stare.string() + "' --no-images --commands '" +
                             (dir_ / "commands.csv").string() + "' --out '" + (dir_ / "seq").string() + "'",
                         dir_);
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_NE(s.err.find("gimbal.mode: stare: replaying commands needs a scenario in gimbal mode track"),
            std::string::npos)
      << s.err;
  std::ofstream(dir_ / "commands.csv") << "frame,t_s,state,track_id,aim_east_m,aim_north_m,aim_up_m,hfov_deg\n"
                                       << "1,0,locked,1,0,0,0,500\n";
  s = RunSkytrack("simulate '" + Write("track.yaml", head + "gimbal: {mode: track, designate: a}\n").string() +
                      "' --no-images --commands '" + (dir_ / "commands.csv").string() + "' --out '" +
                      (dir_ / "seq").string() + "'",
                  dir_);
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_EQ(s.err, (dir_ / "commands.csv").string() + ":2: error: hfov_deg: 500: must be in (0, 180)\n");
}

TEST_F(ValidateCommand, MissingFileExitsTwo) {
  const Result r = RunSkytrack("validate '" + (dir_ / "none.yaml").string() + "'", dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, (dir_ / "none.yaml").string() + ": error: cannot open the scenario file\n");
}

// A named FIFO without a writer used to block `validate` forever: exit 2 at once naming it
// (`timeout` turns a regression into a failure). A pipe (<(...), /dev/stdin) is read; so is a
// file that starts with a UTF-8 byte order mark; a folder is refused by name.
TEST_F(ValidateCommand, AFifoOrAFolderIsRefusedAtOnceAndAPipeIsRead) {
  const fs::path fifo = dir_ / "scenarios" / "f.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const Result r = RunSkytrack("validate '" + fifo.string() + "'", dir_, "timeout 20 ");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, fifo.string() + ": error: cannot read: is a FIFO (named pipe), not a regular "
                                   "file (a pipe is read only when given as <(...) or /dev/stdin)\n");
  const Result folder = RunSkytrack("validate '" + (dir_ / "scenarios").string() + "'", dir_);
  EXPECT_EQ(folder.exit_code, 2);
  EXPECT_EQ(folder.err,
            (dir_ / "scenarios").string() + ": error: cannot read: is a directory (expected a file)\n");
  const std::string text =
      "origin: {latitude_deg: 51.5, longitude_deg: -1.25}\n"
      "entities: [{id: a, waypoints: [{position_m: [0, 0]}]}]\n";
  const fs::path in = Write("walk.yaml", text);
  const Result pipe = RunSkytrack("validate /dev/stdin", dir_, "cat '" + in.string() + "' | timeout 20 ");
  EXPECT_EQ(pipe.exit_code, 0) << pipe.err;
  EXPECT_NE(pipe.out.find("entities:"), std::string::npos) << pipe.out;
  const fs::path bom = Write("bom.yaml", "\xEF\xBB\xBF" + text);
  const Result b = RunSkytrack("validate '" + bom.string() + "'", dir_);
  EXPECT_EQ(b.exit_code, 0) << b.err;
}

TEST_F(ValidateCommand, HelpDescribesTheCommand) {
  const Result r = RunSkytrack("validate --help", dir_);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("resolved scenario"), std::string::npos) << r.out;
}

TEST_F(ValidateCommand, CommittedDefaultScenarioValidates) {
  const Result r =
      RunSkytrack(std::string("validate '") + SKYTRACK_SCENARIOS_DIR + "/three_walkers_field.yaml'", dir_);
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// A scenario in a folder of its own (no ../scenes next to it, no assets_dir) finds the
// project's meshes: SKYTRACK_SCENES_DIR when set, else the source tree's scenes/.
class OutsideTheRepository : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "skytrack_outside_XXXXXX").string();
    dir_ = mkdtemp(tmpl.data());
    fs::create_directories(dir_ / "mine");
    std::ofstream(dir_ / "mine" / "walk.yaml")
        << "origin: {latitude_deg: 51.5, longitude_deg: -1.25}\n"
           "frame_count: 2\n"
           "image: {width_px: 64, height_px: 48}\n"
           "entities: [{id: a, waypoints: [{position_m: [0, 0]}, {position_m: [5, 0]}]}]\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Scenario() const { return (dir_ / "mine" / "walk.yaml").string(); }
  fs::path dir_;
};

TEST_F(OutsideTheRepository, ScenarioWithoutAssetsDirSimulates) {
  ASSERT_FALSE(fs::exists(dir_ / "scenes"));
  const Result v = RunSkytrack("validate '" + Scenario() + "'", dir_);
  ASSERT_EQ(v.exit_code, 0) << v.err;
  EXPECT_NE(v.out.find(std::string("assets_dir: \"") + SKYTRACK_SCENES_DIR + "\""),
            std::string::npos)
      << v.out;
  const fs::path seq = dir_ / "seq";
  const Result r = RunSkytrack("simulate '" + Scenario() + "' --out '" + seq.string() +
                                   "' --frames 2 --no-images",
                               dir_, "env -u SKYTRACK_SCENES_DIR ");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(seq / "gt" / "gt.txt"));
  EXPECT_NE(Slurp(seq / "scenario.resolved.yaml")
                .find(std::string("assets_dir: \"") + SKYTRACK_SCENES_DIR + "\""),
            std::string::npos);
}

TEST_F(OutsideTheRepository, EnvironmentChoosesTheScenesFolderAndNeighboursWin) {
  fs::create_directories(dir_ / "my_scenes");
  std::ofstream(dir_ / "my_scenes" / "person.gltf") << "{}";
  const std::string env = "SKYTRACK_SCENES_DIR='" + (dir_ / "my_scenes").string() + "' ";
  Result r = RunSkytrack("validate '" + Scenario() + "'", dir_, env);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("assets_dir: \"" + (dir_ / "my_scenes").string() + "\""),
            std::string::npos)
      << r.out;
  // A scenes/ folder beside the scenario's folder is the default and comes first.
  fs::create_directories(dir_ / "scenes");
  std::ofstream(dir_ / "scenes" / "person.gltf") << "{}";
  r = RunSkytrack("validate '" + Scenario() + "'", dir_, env);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("assets_dir: \"" + (dir_ / "scenes").string() + "\""),
            std::string::npos)
      << r.out;
  // An explicit assets_dir is never replaced: its missing mesh is the error.
  std::ofstream(dir_ / "mine" / "walk.yaml", std::ios::app) << "assets_dir: nowhere\n";
  r = RunSkytrack("validate '" + Scenario() + "'", dir_, env);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("asset file not found: " + (dir_ / "mine" / "nowhere").string() +
                       "/person.gltf"),
            std::string::npos)
      << r.err;
}

}  // namespace
