// One tracker setup from every command that tracks: `run`, `regress` and `sweep` take
// --tracker-file as `track` does (tests/tracker/track_command_test.cc), and a file's option changes
// the scores exactly as the same --set does. On a tiny scenario (16 frames at 160x96, one walker).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/common/command.h"
#include "tests/common/scenario_text.h"

namespace {

namespace fs = std::filesystem;
using skytrack::testing::CommandResult;
using skytrack::testing::GappedWalkerScenario;
using skytrack::testing::RunSkytrack;
using skytrack::testing::Slurp;

// A track that ends after one miss (default 20) does not bridge the walker's detection gap at
// frames 5-6: a new id after it.
constexpr const char* kFileText = "# short memory\nmht:\n  max_consecutive_misses: 1\n";
constexpr const char* kSameSet = "--set mht.max_consecutive_misses=1";

class TrackerSetupCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("skytrack_setup_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "base.yaml") << GappedWalkerScenario(16);
    std::ofstream(dir_ / "opts.yaml") << kFileText;
  }
  void TearDown() override { fs::remove_all(dir_); }

  CommandResult Run(const std::string& args) { return RunSkytrack(args, dir_); }
  std::string Scenario() const { return (dir_ / "base.yaml").string(); }
  std::string File() const { return "--tracker-file " + (dir_ / "opts.yaml").string(); }
  // `run` of the scenario with `setup` (shell words) into DIR/NAME; returns its scores.json.
  std::string RunScores(const std::string& name, const std::string& setup) {
    const CommandResult r = Run("run " + Scenario() + " --trackers mht-ekf --width 160 --height 96 "
                                "--quiet --out " + (dir_ / name).string() + " " + setup);
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    return Slurp(dir_ / name / "scores.json");
  }

  fs::path dir_;
};

TEST_F(TrackerSetupCommands, RunAppliesATrackerFileExactlyAsTheSameSet) {
  const std::string defaults = RunScores("defaults", "");
  const std::string file = RunScores("file", File());
  const std::string set = RunScores("set", kSameSet);
  ASSERT_FALSE(file.empty());
  EXPECT_TRUE(file == set) << "a file's option scores exactly as the same --set";
  EXPECT_TRUE(file != defaults) << "the file's option reaches the tracker";
  // run.json records what was applied, each setting with its source.
  const nlohmann::json manifest = nlohmann::json::parse(Slurp(dir_ / "file" / "run.json"));
  const nlohmann::json& s = manifest["tracker_setup"]["settings"];
  ASSERT_EQ(s.size(), 1u) << manifest.dump();
  EXPECT_EQ(s[0]["key"], "mht.max_consecutive_misses");
  EXPECT_EQ(s[0]["value"], "1");
  EXPECT_EQ(s[0]["file"], (dir_ / "opts.yaml").string());
  EXPECT_EQ(s[0]["line"], 3);
  EXPECT_EQ(s[0]["column"], 27);
  // --set after the file wins.
  EXPECT_TRUE(RunScores("back", File() + " --set mht.max_consecutive_misses=20") == defaults);
  // The resolved scenario is written once, in the sequence folder.
  EXPECT_TRUE(fs::exists(dir_ / "file" / "sequence" / "scenario.resolved.yaml"));
  EXPECT_FALSE(fs::exists(dir_ / "file" / "scenario.resolved.yaml"));
}

TEST_F(TrackerSetupCommands, RunRefusesABadTrackerFileBeforeAnythingRunsNamingItsPlace) {
  std::ofstream(dir_ / "range.yaml") << "mht:\n  n_scan: 99\n";
  CommandResult r = Run("run " + Scenario() + " --trackers mht-ekf --out " + (dir_ / "never").string() +
                        " --tracker-file " + (dir_ / "range.yaml").string());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find((dir_ / "range.yaml").string() + ":2:11: error: mht.n_scan: 99: must be in [0, 15]"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "never"));
  // A part none of the chosen configurations has.
  r = Run("run " + Scenario() + " --trackers greedy-ekf --out " + (dir_ / "never").string() + " " + File());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find((dir_ / "opts.yaml").string() + ":3:27: error: mht.max_consecutive_misses: 1: "),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "never"));
}

TEST_F(TrackerSetupCommands, RegressChecksATrackerFileExactlyAsTheSameSet) {
  // A baseline of two configurations that any run passes (the scores are compared below).
  const std::string baseline = (dir_ / "baseline.json").string();
  std::ofstream(baseline) << R"({"margin": 0.02, "width_px": 160, "height_px": 96, "scenarios":
    {"base": {"greedy-ekf": {"EAO_oUID": 0, "EAO_aUID": 0, "HOTA": 0, "IDF1": 0, "MOTA": -10},
              "mht-ekf": {"EAO_oUID": 0, "EAO_aUID": 0, "HOTA": 0, "IDF1": 0, "MOTA": -10}}}})";
  const auto check = [&](const std::string& name, const std::string& setup) {
    const CommandResult r = Run("regress --baseline " + baseline + " --out " + (dir_ / name).string() +
                                " " + Scenario() + " " + setup);
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    return Slurp(dir_ / name / "base" / "scores.json");
  };
  const std::string defaults = check("defaults", "");
  const std::string file = check("file", File());
  const std::string set = check("set", kSameSet);
  ASSERT_FALSE(file.empty());
  EXPECT_TRUE(file == set);
  EXPECT_TRUE(file != defaults);
  // Only configurations with the part take it; greedy-ekf scores as in the baseline.
  const nlohmann::json f = nlohmann::json::parse(file), d = nlohmann::json::parse(defaults);
  EXPECT_EQ(f["configurations"]["greedy-ekf"], d["configurations"]["greedy-ekf"]);
  // A baseline records the configurations as registered: --update with settings is refused.
  const CommandResult r = Run("regress --update --baseline " + baseline + " " + Scenario() + " " + kSameSet);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("--set: error: mht.max_consecutive_misses: 1: --update records the configurations as "
                       "registered"),
            std::string::npos)
      << r.err;
}

TEST_F(TrackerSetupCommands, SweepAppliesATrackerFileExactlyAsTheSameSet) {
  std::ofstream(dir_ / "fam.yaml") << "family: tiny\nbase: base.yaml\n"
                                      "run: {width_px: 160, height_px: 96, trackers: [mht-ekf]}\n"
                                      "vary:\n"
                                      "  - {name: gap, knob: gap_length_frames, event: 0, choices: [2, 6]}\n";
  const auto sweep = [&](const std::string& name, const std::string& setup) {
    const CommandResult r = Run("sweep " + (dir_ / "fam.yaml").string() + " --grid --quiet --out " +
                                (dir_ / name).string() + " " + setup);
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    return Slurp(dir_ / name / "summary.json");
  };
  const std::string defaults = sweep("defaults", "");
  const std::string file = sweep("file", File());
  const std::string set = sweep("set", kSameSet);
  ASSERT_FALSE(file.empty());
  EXPECT_TRUE(file == set);
  EXPECT_TRUE(file != defaults);
  // The plan carries the file's settings with their place (a task never reads the file).
  const nlohmann::json plan = nlohmann::json::parse(Slurp(dir_ / "file" / "plan.json"));
  const nlohmann::json& s = plan["run"]["tracker_setup"]["settings"];
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0]["file"], (dir_ / "opts.yaml").string());
  EXPECT_EQ(s[0]["line"], 3);
  // A bad file is exit 2 before anything is planned.
  std::ofstream(dir_ / "bad.yaml") << "mht:\n  n_scan: -1\n";
  const CommandResult r = Run("sweep " + (dir_ / "fam.yaml").string() + " --grid --quiet --out " +
                              (dir_ / "never").string() + " --tracker-file " + (dir_ / "bad.yaml").string());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find((dir_ / "bad.yaml").string() + ":2:11: error: mht.n_scan: -1: must be in [0, 15]"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "never" / "plan.json"));
}

}  // namespace
