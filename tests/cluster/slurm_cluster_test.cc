// skytrack sweep --slurm through a real single-node Slurm (tools/slurm-local), when
// SKYTRACK_SLURM_TESTS=1 (root, Debian's slurm-wlm and munge): the merged table equals the local
// --jobs 2 sweep's byte for byte; a re-submission runs only the sample without a result; a task
// cancelled while it runs is reported by the merge with its index and error, one cancelled before it
// ran as missing, and the merge of the others completes. Without the variable every test is
// skipped with a message. The tracklet dataset generated in shards equals the local one.
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/common/command.h"
#include "tests/common/scenario_text.h"

namespace {

namespace fs = std::filesystem;
using skytrack::testing::GappedWalkerScenario;
using skytrack::testing::RunSkytrack;
using skytrack::testing::Slurp;

// A shell command's exit status and stdout.
int Shell(const std::string& cmd, std::string* out = nullptr) {
  std::string text;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) text.append(buf, n);
  const int status = pclose(p);
  if (out) *out = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class SlurmSweep : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const char* on = std::getenv("SKYTRACK_SLURM_TESTS");
    if (!on || std::string(on) != "1") return;
    cluster_ = fs::path(::testing::TempDir()) / ("skytrack_slurm_cluster_" + std::to_string(::getpid()));
    std::string out;
    const int rc = Shell("'" SKYTRACK_SOURCE_DIR "/tools/slurm-local' start '" + cluster_.string() + "' 2>&1", &out);
    if (rc != 0) {
      start_error_ = "tools/slurm-local start failed (exit " + std::to_string(rc) + "): " + out;
      return;
    }
    ::setenv("SLURM_CONF", (cluster_ / "slurm.conf").c_str(), 1);
    up_ = true;
  }
  static void TearDownTestSuite() {
    if (!cluster_.empty()) Shell("'" SKYTRACK_SOURCE_DIR "/tools/slurm-local' stop '" + cluster_.string() + "' 2>&1");
  }

  void SetUp() override {
    const char* on = std::getenv("SKYTRACK_SLURM_TESTS");
    if (!on || std::string(on) != "1")
      GTEST_SKIP() << "the Slurm tests run with SKYTRACK_SLURM_TESTS=1 (root, slurm-wlm and munge "
                      "installed: bash tools/install-deps); skipped";
    ASSERT_TRUE(up_) << start_error_;
    dir_ = fs::path(::testing::TempDir()) /
           ("skytrack_slurm_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  // A family of three samples (gap 2, 4, 6) of a base with `frames` frames.
  std::string Family(int frames, int width, int height) {
    std::ofstream(dir_ / "base.yaml") << GappedWalkerScenario(frames);
    std::ofstream(dir_ / "fam.yaml")
        << "family: tiny\nbase: base.yaml\n"
        << "run: {width_px: " << width << ", height_px: " << height << ", trackers: [greedy-ekf, mht-ekf]}\n"
        << "vary:\n  - {name: gap, knob: gap_length_frames, event: 0, choices: [2, 4, 6]}\n";
    return (dir_ / "fam.yaml").string();
  }
  skytrack::testing::CommandResult Run(const std::string& args) { return RunSkytrack(args, dir_); }

  static std::string Job(const fs::path& out, const char* key) {
    return nlohmann::json::parse(Slurp(out / "slurm" / "jobs.json"))[key].get<std::string>();
  }
  // Waits until Slurm lists the job as neither pending nor running (done, failed or cancelled).
  static bool WaitGone(const std::string& id, int seconds) {
    for (int i = 0; i < seconds * 4; ++i) {
      std::string out;
      // Slurm keeps an ended job's record for MinJobAge (600 s): an error here is the controller
      // being busy, not the job being gone.
      if (Shell("squeue -h -o %i -j " + id + " 2>/dev/null", &out) == 0 &&
          out.find_first_not_of(" \n") == std::string::npos)
        return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    return false;
  }

  static fs::path cluster_;
  static bool up_;
  static std::string start_error_;
  fs::path dir_;
};

fs::path SlurmSweep::cluster_;
bool SlurmSweep::up_ = false;
std::string SlurmSweep::start_error_;

TEST_F(SlurmSweep, TheMergedTableEqualsTheLocalSweepsByteForByteAndResubmittingRunsOnlyTheMissing) {
  const std::string family = Family(16, 160, 96);
  const fs::path local = dir_ / "local", slurm = dir_ / "slurm";
  ASSERT_EQ(Run("sweep " + family + " --grid --jobs 2 --quiet --out " + local.string()).exit_code, 0);

  auto r = Run("sweep " + family + " --grid --slurm --array-parallel 2 --out " + slurm.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("to run as array tasks 0-2%2"), std::string::npos) << r.out;
  ASSERT_TRUE(WaitGone(Job(slurm, "merge_job_id"), 120)) << "the merge job did not end in 120 s";
  for (const char* f : {"summary.json", "summary.csv", "samples.csv"})
    EXPECT_EQ(Slurp(slurm / f), Slurp(local / f)) << f << " differs from the local sweep's";
  EXPECT_NE(Slurp(slurm / "slurm" / "logs" / "merge.out").find("wrote " + (slurm / "summary.json").string()),
            std::string::npos);

  // A lost result: only that sample is submitted again, and the table comes back the same.
  fs::remove(slurm / "samples" / "1" / "result.json");
  fs::remove(slurm / "summary.json");
  r = Run("sweep " + family + " --grid --slurm --out " + slurm.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("2 already done, 1 to run as array tasks 1\n"), std::string::npos) << r.out;
  ASSERT_TRUE(WaitGone(Job(slurm, "merge_job_id"), 120));
  EXPECT_EQ(Slurp(slurm / "summary.json"), Slurp(local / "summary.json"));

  // Everything done: nothing is submitted.
  r = Run("sweep " + family + " --grid --slurm --out " + slurm.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("nothing to submit"), std::string::npos) << r.out;
}

TEST_F(SlurmSweep, ACancelledTaskIsReportedByTheMergeWithItsIndexAndTheOthersMerge) {
  // Samples long enough (600 frames at 640x360, seconds each) to cancel one while it runs.
  const std::string family = Family(600, 640, 360);
  const fs::path out = dir_ / "out";
  auto r = Run("sweep " + family + " --grid --slurm --array-parallel 1 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string array = Job(out, "array_job_id");
  // Task 0 runs first (one at a time): cancel it once it runs.
  bool running = false;
  for (int i = 0; i < 240 && !running; ++i) {
    std::string state;
    Shell("squeue -h -o %T -j " + array + "_0 2>/dev/null", &state);
    running = state.find("RUNNING") != std::string::npos;
    if (!running) std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  ASSERT_TRUE(running) << "task 0 never ran";
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_EQ(Shell("scancel " + array + "_0"), 0);
  // Task 2, still pending behind the limit, never runs: no result at all.
  ASSERT_EQ(Shell("scancel " + array + "_2"), 0);
  ASSERT_TRUE(WaitGone(Job(out, "merge_job_id"), 240)) << "the merge job did not end";

  const auto summary = nlohmann::json::parse(Slurp(out / "summary.json"));
  EXPECT_EQ(summary["ok"], 1);
  ASSERT_EQ(summary["failed"].size(), 1u) << summary["failed"].dump();
  EXPECT_EQ(summary["failed"][0]["index"], 0);
  EXPECT_EQ(summary["failed"][0]["error"], "the Slurm task was stopped by SIGTERM (scancel or its time limit)");
  EXPECT_EQ(summary["missing"], nlohmann::json({2}));
  EXPECT_NE(Slurp(out / "slurm" / "logs" / "merge.out").find("failed: sample 0 (gap=2): the Slurm task was stopped"),
            std::string::npos);
  EXPECT_NE(Slurp(out / "slurm" / "logs" / "merge.out").find("missing: sample 2: no result"), std::string::npos);
  // The failed and the missing sample are what a re-submission runs.
  r = Run("sweep " + family + " --grid --slurm --dry-run --out " + out.string());
  EXPECT_NE(r.out.find("1 already done, 2 to run as array tasks 0,2\n"), std::string::npos) << r.out;
}

// The tracklet dataset in shards of 2 sequences through Slurm equals the local dataset byte for byte
// (less plan.json and slurm/).
TEST_F(SlurmSweep, TheTrackletDatasetInShardsEqualsTheLocalOneByteForByte) {
  const std::string opts = " --sequences 4 --frames 16 --width 96 --height 64 --seed 3 --assets '" SKYTRACK_SOURCE_DIR "/scenes'";
  const fs::path local = dir_ / "local", slurm = dir_ / "slurm";
  ASSERT_EQ(Run("dataset tracklets --quiet --out " + local.string() + opts).exit_code, 0);
  auto r = Run("dataset tracklets --slurm --shard-size 2 --out " + slurm.string() + opts);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("4 sequences in 2 shards of 2, 2 to run as array tasks 0-1"), std::string::npos) << r.out;
  ASSERT_TRUE(WaitGone(Job(slurm, "merge_job_id"), 120)) << "the merge job did not end in 120 s";
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(local)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), local);
    EXPECT_EQ(Slurp(slurm / rel), Slurp(e.path())) << rel;
    ++files;
  }
  EXPECT_GT(files, 4u * 8u);
  EXPECT_TRUE(fs::exists(slurm / "manifest.json"));
}

}  // namespace
