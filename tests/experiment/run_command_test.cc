// `skytrack run` and `skytrack regress` as a user runs them: bad options and a bad baseline
// are exit 2 naming the option or the file and key.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;

// A folder of this test process (tests of several build trees may run at once on one machine).
fs::path Scratch() {
  const fs::path dir = fs::path(::testing::TempDir()) / ("skytrack_run_command_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

struct Result {
  int rc = -1;
  std::string out;  // stdout and stderr
};

Result RunSkytrack(const std::string& args) {
  const fs::path log = Scratch() / "skytrack_run_command.log";
  const std::string cmd = std::string(SKYTRACK_BINARY) + " " + args + " >" + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::stringstream s;
  s << std::ifstream(log).rdbuf();
  fs::remove(log);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, s.str()};
}

const std::string kScenario = std::string(SKYTRACK_SCENARIOS_DIR) + "/three_walkers_field.yaml";

TEST(RunCommand, OutOfRangeOptionsAreExitTwoNamingTheOption) {
  const std::string out = (Scratch() / "skytrack_run_command_out").string();
  Result r = RunSkytrack("run " + kScenario + " --out " + out + " --frames -5");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find("--frames: -5: must be an integer in [1, 1000000]"), std::string::npos) << r.out;
  r = RunSkytrack("run " + kScenario + " --out " + out + " --frames 0");
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.out.find("1797693134862315708"), std::string::npos) << r.out;
  r = RunSkytrack("run " + kScenario + " --out " + out + " --width 100000");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find("--width: 100000: must be an integer in [16, 8192]"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("three_walkers_field.yaml"), std::string::npos) << "not the scenario's fault";
  EXPECT_FALSE(fs::exists(out)) << "nothing runs on a bad option";
}

TEST(RegressCommand, ABaselineWithAStringWhereANumberBelongsIsExitTwoNamingFileAndKey) {
  const fs::path baseline = Scratch() / "skytrack_bad_baseline.json";
  std::ofstream(baseline) << R"({"margin": 0.02, "width_px": "640", "height_px": 360, "scenarios": {}})";
  const Result r = RunSkytrack("regress --baseline " + baseline.string() + " " + kScenario);
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find(baseline.string() + ": error: width_px: \"640\": must be an integer in [16, 8192]"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("internal error"), std::string::npos) << r.out;
}

TEST(RegressCommand, RegisteredConfigurationsTheBaselineLacksAreReportedAndDoNotFail) {
  const fs::path dir = Scratch() / "skytrack_regress_subset";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path baseline = dir / "baseline.json";
  std::ofstream(baseline) << R"({"margin": 0.02, "width_px": 64, "height_px": 48, "scenarios":
    {"three_walkers_field": {"greedy-ekf": {"EAO_oUID": 0, "EAO_aUID": 0, "HOTA": 0, "IDF1": 0,
     "MOTA": -10}}}})";
  const Result r = RunSkytrack("regress --baseline " + baseline.string() + " --out " +
                               (dir / "runs").string() + " " + kScenario);
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("regress: three_walkers_field: mht-ekf: not in baseline"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("regress: every score within 0.02 of its baseline"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "runs" / "three_walkers_field" / "tracks" / "greedy-ekf.txt"));
  EXPECT_FALSE(fs::exists(dir / "runs" / "three_walkers_field" / "tracks" / "mht-ekf.txt"))
      << "only the baseline's configurations run";
}

TEST(RunCommand, BadSeedListsAreExitTwoBeforeAnythingRuns) {
  const std::string out = (Scratch() / "skytrack_run_command_seeds").string();
  Result r = RunSkytrack("run " + kScenario + " --out " + out + " --seeds 5-1");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find("--seeds: 5-1: range '5-1': A-B needs A <= B"), std::string::npos) << r.out;
  r = RunSkytrack("run " + kScenario + " --out " + out + " --seeds 1-2 --seed 4");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.out.find("--seed: 4: give either --seed or --seeds, not both"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out)) << "nothing runs on a bad option";
}

TEST(RunCommand, ASeedsRunWritesEachSeedsRunAndTheSummaryWithIntervals) {
  const fs::path out = Scratch() / "skytrack_run_command_seeds_ok";
  fs::remove_all(out);
  const Result r = RunSkytrack("run " + kScenario + " --out " + out.string() +
                               " --seeds 3-4 --trackers greedy-ekf --width 96 --height 64 --frames 12 --quiet");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("seeds 3-4 (2): mean +- 95 % interval of the mean"), std::string::npos) << r.out;
  std::ifstream in(out / "scores.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"ci95\""), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "seeds" / "3" / "run.json"));
  EXPECT_TRUE(fs::exists(out / "seeds" / "4" / "tracks" / "greedy-ekf.txt"));
  EXPECT_TRUE(fs::exists(out / "run.json"));
}

TEST(SweepFloorsCommand, FloorsWithoutASearchAreExitTwo) {
  const Result r = RunSkytrack("sweep " + std::string(SKYTRACK_SCENARIOS_DIR) +
                               "/families/walker_gap.yaml --samples 2 --floors x.json --out " +
                               (Scratch() / "never").string());
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("--target, --search-seeds and --floors are for --search"), std::string::npos) << r.out;
}

}  // namespace
