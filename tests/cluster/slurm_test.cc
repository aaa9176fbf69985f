// cluster/slurm.h without a cluster: the --array list, shell quoting, the scripts a dry run
// writes, and a submission through a stand-in sbatch (job ids parsed, the merge depends on the
// array with afterany, jobs.json written; a failing sbatch is an error carrying its output).
#include "cluster/slurm.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "tests/common/command.h"

namespace {

namespace fs = std::filesystem;
using skytrack::cluster::ArrayJob;
using skytrack::cluster::ArraySpec;
using skytrack::cluster::ShellQuote;
using skytrack::cluster::SlurmOptions;
using skytrack::cluster::SubmitArray;
using skytrack::testing::Slurp;

TEST(ArraySpec, JoinsRunsOfConsecutiveIndicesAndAddsTheParallelLimit) {
  EXPECT_EQ(ArraySpec({0, 1, 2, 3}, 0), "0-3");
  EXPECT_EQ(ArraySpec({3, 7, 12, 13, 14, 15}, 0), "3,7,12-15");
  EXPECT_EQ(ArraySpec({5}, 2), "5%2");
  EXPECT_EQ(ArraySpec({0, 2, 3}, 1), "0,2-3%1");
}

TEST(ShellQuote, LeavesPlainWordsAndQuotesTheRest) {
  EXPECT_EQ(ShellQuote("/a/b-c_d.e"), "/a/b-c_d.e");
  EXPECT_EQ(ShellQuote("a b"), "'a b'");
  EXPECT_EQ(ShellQuote("it's"), "'it'\\''s'");
  EXPECT_EQ(ShellQuote("$HOME"), "'$HOME'");
  EXPECT_EQ(ShellQuote(""), "''");
}

class Submit : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("skytrack_cluster_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    job_.name = "skytrack-test";
    job_.dir = (dir_ / "out dir").string();
    job_.shard_command = {"/bin/prog", "task", job_.dir, "--index", skytrack::cluster::kShardToken};
    job_.failure_command = {"/bin/prog", "task", job_.dir, "--index", skytrack::cluster::kShardToken, "--fail"};
    job_.merge_command = {"/bin/prog", "merge", job_.dir};
    job_.shards = {0, 1, 2, 5};
  }
  void TearDown() override { fs::remove_all(dir_); }
  // A stand-in sbatch: logs its arguments, prints `reply` and exits `rc`.
  std::string FakeSbatch(const std::string& reply, int rc) {
    const fs::path p = dir_ / "sbatch";
    std::ofstream(p) << "#!/bin/sh\necho \"$@\" >> '" << (dir_ / "calls.txt").string() << "'\n"
                     << "echo '" << reply << "'\nexit " << rc << "\n";
    fs::permissions(p, fs::perms::owner_all);
    return p.string();
  }
  fs::path dir_;
  ArrayJob job_;
};

TEST_F(Submit, DryRunWritesBothScriptsAndPrintsTheCommandsWithoutSubmitting) {
  SlurmOptions o;
  o.dry_run = true;
  o.partition = "cpu";
  o.array_parallel = 2;
  o.sbatch_options = {"--time=00:10:00"};
  o.sbatch = FakeSbatch("1", 0);
  const auto s = SubmitArray(job_, o);
  EXPECT_EQ(s.array_spec, "0-2,5%2");
  EXPECT_TRUE(s.array_job_id.empty());
  EXPECT_FALSE(fs::exists(dir_ / "calls.txt")) << "a dry run must not call sbatch";
  EXPECT_FALSE(fs::exists(fs::path(job_.dir) / "slurm" / "jobs.json"));
  ASSERT_EQ(s.commands.size(), 2u);
  EXPECT_NE(s.commands[0].find("--parsable --array=0-2,5%2 '" + job_.dir + "/slurm/array.sbatch'"), std::string::npos)
      << s.commands[0];
  EXPECT_NE(s.commands[1].find("--dependency=afterany:<array job id>"), std::string::npos) << s.commands[1];

  const std::string array = Slurp(s.array_script);
  EXPECT_NE(array.find("#SBATCH --partition=cpu\n"), std::string::npos) << array;
  EXPECT_NE(array.find("#SBATCH --time=00:10:00\n"), std::string::npos) << array;
  EXPECT_NE(array.find("#SBATCH --output=" + job_.dir + "/slurm/logs/task-%a.out\n"), std::string::npos) << array;
  EXPECT_NE(array.find("/bin/prog task '" + job_.dir + "' --index \"$SLURM_ARRAY_TASK_ID\" &\n"), std::string::npos)
      << array;
  EXPECT_NE(array.find("trap on_term TERM"), std::string::npos) << array;
  EXPECT_NE(array.find("--index \"$SLURM_ARRAY_TASK_ID\" --fail 'the Slurm task was stopped by SIGTERM"),
            std::string::npos) << array;
  const std::string merge = Slurp(s.merge_script);
  EXPECT_NE(merge.find("#SBATCH --job-name=skytrack-test-merge\n"), std::string::npos) << merge;
  EXPECT_NE(merge.find("exec /bin/prog merge '" + job_.dir + "'\n"), std::string::npos) << merge;
}

TEST_F(Submit, SubmitsTheArrayThenTheMergeAfteranyAndRecordsTheJobs) {
  SlurmOptions o;
  o.sbatch = FakeSbatch("4242;cluster", 0);
  const auto s = SubmitArray(job_, o);
  EXPECT_EQ(s.array_job_id, "4242");
  EXPECT_EQ(s.merge_job_id, "4242");
  const std::string calls = Slurp(dir_ / "calls.txt");
  EXPECT_EQ(calls, "--parsable --array=0-2,5 " + job_.dir + "/slurm/array.sbatch\n"
                   "--parsable --dependency=afterany:4242 " + job_.dir + "/slurm/merge.sbatch\n");
  const auto jobs = nlohmann::json::parse(Slurp(fs::path(job_.dir) / "slurm" / "jobs.json"));
  EXPECT_EQ(jobs["array_job_id"], "4242");
  EXPECT_EQ(jobs["array"], "0-2,5");
  EXPECT_EQ(jobs["shards"], nlohmann::json({0, 1, 2, 5}));
}

TEST_F(Submit, AFailingSbatchIsAnErrorWithItsOutput) {
  SlurmOptions o;
  o.sbatch = FakeSbatch("sbatch: error: invalid partition specified: nope", 1);
  try {
    SubmitArray(job_, o);
    FAIL() << "no error";
  } catch (const skytrack::cluster::SlurmError& e) {
    EXPECT_NE(std::string(e.what()).find("invalid partition specified: nope"), std::string::npos) << e.what();
  }
  o.sbatch = FakeSbatch("Submitted batch job 12", 0);  // not --parsable's output
  EXPECT_THROW(SubmitArray(job_, o), skytrack::cluster::SlurmError);
}

TEST_F(Submit, BadOptionsAreInputErrorsNamingTheOption) {
  SlurmOptions o;
  o.sbatch_options = {"time=1"};
  try {
    SubmitArray(job_, o);
    FAIL() << "no error";
  } catch (const skytrack::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--sbatch-option: time=1: must be one sbatch option starting with --"),
              std::string::npos) << e.what();
  }
}

}  // namespace
