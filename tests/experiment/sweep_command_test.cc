// `skytrack sweep` as a user runs it, on a tiny family (16 frames at 160x96, two configurations):
// every sample of a grid runs on worker processes and merges deterministically; an interrupted
// sweep resumes (a deleted or half-written result is run again, nothing else); a failing sample
// is reported with its error while the others complete; a bad family is exit 2 naming the key;
// a breaking-point search answers per configuration and resumes too.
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
using skytrack::testing::GappedWalkerScenario;
using skytrack::testing::RunSkytrack;
using skytrack::testing::Slurp;

class SweepCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("skytrack_sweep_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "base.yaml") << GappedWalkerScenario(16);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A family of the tiny base with these vary lines.
  std::string Family(const std::string& vary, const std::string& name = "fam.yaml") {
    std::ofstream(dir_ / name) << "family: tiny\nbase: base.yaml\n"
                                  "run: {width_px: 160, height_px: 96, trackers: [greedy-ekf, mht-ekf]}\n"
                                  "vary:\n" << vary;
    return (dir_ / name).string();
  }
  std::string TwoByTwo() {
    return Family("  - {name: gap, knob: gap_length_frames, event: 0, choices: [2, 6]}\n"
                  "  - {name: clutter, path: detector.clutter_per_frame, choices: [0, 2]}\n");
  }
  std::string Three() {
    return Family("  - {name: gap, knob: gap_length_frames, event: 0, choices: [2, 4, 6]}\n");
  }
  skytrack::testing::CommandResult Run(const std::string& args) { return RunSkytrack(args, dir_); }
  static nlohmann::json Json(const fs::path& p) { return nlohmann::json::parse(Slurp(p)); }

  fs::path dir_;
};

TEST_F(SweepCommand, AGridRunsEverySampleOnWorkersAndMergesDeterministically) {
  const std::string family = TwoByTwo();
  const fs::path out = dir_ / "out";
  const auto r = Run("sweep " + family + " --grid --jobs 2 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("sweep: 4 samples, 0 already done, running 4 on 2 workers"), std::string::npos) << r.err;
  const nlohmann::json plan = Json(out / "plan.json");
  ASSERT_EQ(plan["samples"].size(), 4u);
  EXPECT_EQ(plan["samples"][1]["parameters"], (nlohmann::json{{"gap", 2}, {"clutter", 2.0}}));
  for (int k = 0; k < 4; ++k) {
    const nlohmann::json res = Json(out / "samples" / std::to_string(k) / "result.json");
    EXPECT_EQ(res["status"], "ok") << k;
    EXPECT_EQ(res["key"], plan["samples"][k]["key"]);
    EXPECT_TRUE(res["scores"]["configurations"].contains("mht-ekf"));
    EXPECT_TRUE(fs::exists(out / "samples" / std::to_string(k) / "run" / "tracks" / "greedy-ekf.txt"));
    EXPECT_FALSE(fs::exists(out / "samples" / std::to_string(k) / "run" / "sequence" / "img1"))
        << "frame images are removed unless --keep-images";
  }
  const nlohmann::json s = Json(out / "summary.json");
  EXPECT_EQ(s["samples"], 4);
  EXPECT_EQ(s["ok"], 4);
  EXPECT_TRUE(s["failed"].empty());
  const nlohmann::json& hota = s["configurations"]["mht-ekf"]["metrics"]["HOTA"];
  EXPECT_EQ(hota["n"], 4);
  EXPECT_LE(hota["min"].get<double>(), hota["mean"].get<double>());
  EXPECT_GE(hota["max"].get<double>(), hota["mean"].get<double>());
  ASSERT_EQ(s["bins"].size(), 2u);
  EXPECT_EQ(s["bins"][0]["parameter"], "gap");
  EXPECT_EQ(s["bins"][0]["bins"].size(), 2u);
  EXPECT_EQ(s["bins"][0]["bins"][1]["lo"], 6);
  EXPECT_EQ(s["bins"][0]["bins"][1]["samples"], 2);
  EXPECT_EQ(s["bins"][0]["bins"][1]["configurations"]["greedy-ekf"]["metrics"]["IDF1"]["n"], 2);
  EXPECT_EQ(Slurp(out / "summary.csv").rfind("configuration,parameter,bin_lo,bin_hi,metric,n,mean,std,min,max\n", 0), 0u);
  const std::string samples_csv = Slurp(out / "samples.csv");
  EXPECT_EQ(samples_csv.rfind("index,status,seed,gap,clutter,configuration,", 0), 0u) << samples_csv.substr(0, 200);
  EXPECT_EQ(std::count(samples_csv.begin(), samples_csv.end(), '\n'), 1 + 4 * 2) << "a row per sample and configuration";
  EXPECT_NE(r.out.find("IDF1 (mean) by gap:"), std::string::npos) << r.out;

  // The same sweep with one worker: the same merged files, byte for byte.
  const fs::path again = dir_ / "again";
  const auto r2 = Run("sweep " + family + " --grid --jobs 1 --quiet --out " + again.string());
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_EQ(Slurp(again / "summary.json"), Slurp(out / "summary.json"));
  EXPECT_EQ(Slurp(again / "summary.csv"), Slurp(out / "summary.csv"));
  EXPECT_EQ(Slurp(again / "samples.csv"), Slurp(out / "samples.csv"));
  EXPECT_EQ(Slurp(again / "plan.json"), Slurp(out / "plan.json"));
}

TEST_F(SweepCommand, AnInterruptedSweepRunsOnlyTheMissingAndHalfWrittenSamples) {
  const std::string family = Three();
  const fs::path out = dir_ / "out";
  ASSERT_EQ(Run("sweep " + family + " --grid --jobs 2 --quiet --out " + out.string()).exit_code, 0);
  const std::string summary = Slurp(out / "summary.json");
  const fs::path r0 = out / "samples" / "0" / "result.json";
  const fs::path r1 = out / "samples" / "1" / "result.json";
  const fs::path r2 = out / "samples" / "2" / "result.json";
  const std::string first = Slurp(r0), second = Slurp(r2);
  const auto time0 = fs::last_write_time(r0);
  fs::remove(r1);                                            // never written (killed before)
  std::ofstream(r2, std::ios::trunc) << second.substr(0, second.size() / 2);  // cut short

  const auto r = Run("sweep " + family + " --grid --jobs 2 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("sweep: 3 samples, 1 already done, running 2 on 2 workers"), std::string::npos) << r.err;
  EXPECT_EQ(fs::last_write_time(r0), time0) << "the complete sample did not run again";
  EXPECT_EQ(Slurp(r0), first);
  EXPECT_EQ(Slurp(r2), second) << "the half-written result was run again, to the same result";
  EXPECT_EQ(Slurp(out / "summary.json"), summary);

  // A result of another plan (the family changed) does not count either.
  const std::string other = Family("  - {name: gap, knob: gap_length_frames, event: 0, choices: [2, 4, 7]}\n",
                                   "other.yaml");
  const auto r3 = Run("sweep " + other + " --grid --plan-only --out " + out.string());
  ASSERT_EQ(r3.exit_code, 0) << r3.err;
  const auto r4 = Run("sweep " + other + " --grid --out " + out.string());
  ASSERT_EQ(r4.exit_code, 0) << r4.err;
  EXPECT_NE(r4.err.find("sweep: 3 samples, 2 already done, running 1 on 1 worker"), std::string::npos) << r4.err;
}

TEST_F(SweepCommand, AFailingSampleIsReportedWithItsErrorAndTheOthersComplete) {
  const std::string family = Three();
  const fs::path out = dir_ / "out";
  ASSERT_EQ(Run("sweep " + family + " --grid --plan-only --out " + out.string()).exit_code, 0);
  // Sample 1 cannot write its run folder: a file stands where the folder goes.
  fs::create_directories(out / "samples" / "1");
  std::ofstream(out / "samples" / "1" / "run") << "not a folder";
  const auto r = Run("sweep " + family + " --grid --jobs 2 --out " + out.string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("sweep: sample 1 (gap=4): failed: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot create output folder"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sweep: 1 of 3 samples failed"), std::string::npos) << r.err;
  const nlohmann::json s = Json(out / "summary.json");
  EXPECT_EQ(s["ok"], 2);
  ASSERT_EQ(s["failed"].size(), 1u);
  EXPECT_EQ(s["failed"][0]["index"], 1);
  EXPECT_EQ(s["failed"][0]["parameters"]["gap"], 4);
  EXPECT_NE(s["failed"][0]["error"].get<std::string>().find("cannot create output folder"), std::string::npos);
  EXPECT_EQ(s["configurations"]["greedy-ekf"]["samples"], 2);
  EXPECT_EQ(Json(out / "samples" / "0" / "result.json")["status"], "ok");
  EXPECT_EQ(Json(out / "samples" / "2" / "result.json")["status"], "ok");
  EXPECT_NE(r.out.find("failed: sample 1 (gap=4): "), std::string::npos) << r.out;

  // The cause removed, a rerun runs the failed sample only.
  fs::remove(out / "samples" / "1" / "run");
  const auto again = Run("sweep " + family + " --grid --out " + out.string());
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("2 already done, running 1"), std::string::npos) << again.err;
}

TEST_F(SweepCommand, TheTaskAndMergeStepsRunOnTheirOwn) {
  const std::string family = Three();
  const fs::path out = dir_ / "out";
  ASSERT_EQ(Run("sweep " + family + " --grid --plan-only --out " + out.string()).exit_code, 0);
  const auto bad = Run("sweep-task " + out.string() + " --index 3");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--index: error: 3: must be below 3 (the number of samples in"), std::string::npos) << bad.err;
  const auto task = Run("sweep-task " + out.string() + " --index 2");
  ASSERT_EQ(task.exit_code, 0) << task.err;
  EXPECT_EQ(Json(out / "samples" / "2" / "result.json")["status"], "ok");
  const auto merge = Run("sweep-merge " + out.string());
  EXPECT_EQ(merge.exit_code, 1) << "two samples have no result yet";
  const nlohmann::json s = Json(out / "summary.json");
  EXPECT_EQ(s["ok"], 1);
  EXPECT_EQ(s["missing"], (nlohmann::json{0, 1}));
}

TEST_F(SweepCommand, ABadFamilyOrCommandLineIsExitTwoBeforeAnythingRuns) {
  const std::string bad = Family("  - {name: gap, knob: gap_length_frames, event: 0, range: {min: 5, max: 2}}\n");
  const fs::path out = dir_ / "out";
  auto r = Run("sweep " + bad + " --grid --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(bad + ":5:73: error: vary[0].range.max: 2: must be >= min (5)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  const std::string family = Three();
  r = Run("sweep " + family + " --grid --samples 3 --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("give exactly one of --samples N, --grid and --search PARAM"), std::string::npos) << r.err;
  r = Run("sweep " + family + " --grid --trackers nope --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--trackers: nope: unknown tracker configuration"), std::string::npos) << r.err;
  r = Run("sweep " + family + " --search gap --target 'IDF1=0.5' --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--target: IDF1=0.5: must be METRIC OP NUMBER"), std::string::npos) << r.err;
  r = Run("sweep " + family + " --search nope --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--search: error: nope: not a parameter of"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "plan.json"));
}

// --slurm --dry-run (docs/cluster.md): the plan and both scripts, the two sbatch commands printed,
// nothing submitted; the array lists only the samples without an ok result; Slurm options
// without --slurm, and --slurm with --jobs or --search, are exit 2. No Slurm needed.
TEST_F(SweepCommand, SlurmDryRunWritesThePlanAndScriptsOfTheSamplesLeftToRun) {
  const std::string family = Three();
  const fs::path out = dir_ / "out";
  auto r = Run("sweep " + family + " --grid --slurm --dry-run --array-parallel 2 --partition cpu --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 to run as array tasks 0-2%2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sbatch --parsable --array=0-2%2 " + (out / "slurm" / "array.sbatch").string()),
            std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--dependency=afterany:<array job id> " + (out / "slurm" / "merge.sbatch").string()),
            std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "plan.json"));
  EXPECT_FALSE(fs::exists(out / "slurm" / "jobs.json"));
  const std::string array = Slurp(out / "slurm" / "array.sbatch");
  EXPECT_NE(array.find(" sweep-task " + out.string() + " --index \"$SLURM_ARRAY_TASK_ID\" --quiet &"),
            std::string::npos) << array;
  EXPECT_NE(array.find("#SBATCH --partition=cpu"), std::string::npos) << array;
  EXPECT_NE(Slurp(out / "slurm" / "merge.sbatch").find(" sweep-merge " + out.string()), std::string::npos);

  // Sample 1 done (as a task would): only 0 and 2 are left; a stopped task's record is a failure.
  ASSERT_EQ(Run("sweep-task " + out.string() + " --index 1 --quiet").exit_code, 0);
  r = Run("sweep-task " + out.string() + " --index 1 --record-failure 'stopped'");
  EXPECT_NE(r.out.find("kept the result of sample 1"), std::string::npos) << r.out;
  r = Run("sweep " + family + " --grid --slurm --dry-run --out " + out.string());
  EXPECT_NE(r.out.find("1 already done, 2 to run as array tasks 0,2\n"), std::string::npos) << r.out;
  ASSERT_EQ(Run("sweep-task " + out.string() + " --index 2 --record-failure 'stopped by SIGTERM'").exit_code, 0);
  r = Run("sweep-merge " + out.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("failed: sample 2 (gap=6): stopped by SIGTERM"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("missing: sample 0: no result"), std::string::npos) << r.out;

  r = Run("sweep " + family + " --grid --partition cpu --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--partition, --array-parallel, --sbatch-option and --dry-run are for --slurm"),
            std::string::npos) << r.err;
  r = Run("sweep " + family + " --grid --slurm --jobs 2 --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("it does not take --search, --plan-only or --jobs"), std::string::npos) << r.err;
  r = Run("sweep " + family + " --grid --slurm --dry-run --sbatch-option time=1 --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--sbatch-option: time=1: must be one sbatch option starting with --"), std::string::npos)
      << r.err;
}

TEST_F(SweepCommand, ASearchAnswersPerConfigurationAndResumes) {
  const std::string family =
      Family("  - {name: gap, knob: gap_length_frames, event: 0, range: {min: 1, max: 8, step: 1}}\n");
  const fs::path out = dir_ / "out";
  const auto r = Run("sweep " + family + " --search gap --target 'IDF1>=0.6' --search-seeds 1 --jobs 2 --out " +
                     out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = Json(out / "search.json");
  EXPECT_EQ(s["parameter"], "gap");
  EXPECT_EQ(s["target"], "IDF1>=0.6");
  EXPECT_EQ(s["values"], 8);
  for (const std::string c : {"greedy-ekf", "mht-ekf"}) {
    const nlohmann::json& a = s["configurations"][c];
    const std::string outcome = a["outcome"];
    EXPECT_TRUE(outcome == "boundary" || outcome == "meets_everywhere" || outcome == "fails_everywhere") << outcome;
    EXPECT_LE(a["probes"].size(), 5u) << "2 + ceil(log2 8)";
    for (const auto& p : a["probes"])
      EXPECT_EQ(p["pass"].get<bool>(), p["mean"].get<double>() >= 0.6) << p;
    if (outcome == "boundary") {
      EXPECT_EQ(std::abs(a["last_pass"].get<double>() - a["first_fail"].get<double>()), 1.0);
    }
    EXPECT_NE(r.out.find(c), std::string::npos);
  }
  EXPECT_EQ(Json(out / "plan.json")["mode"], "search");
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  // Run again: every probe has its result, nothing runs, the same answer.
  const std::string first = Slurp(out / "search.json");
  const auto again = Run("sweep " + family + " --search gap --target 'IDF1>=0.6' --search-seeds 1 --out " +
                         out.string());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.err.find("search round"), std::string::npos) << again.err;
  EXPECT_EQ(Slurp(out / "search.json"), first);
}

}  // namespace
