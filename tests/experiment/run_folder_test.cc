// A run's folder tells a complete run from an interrupted one: run.json is written last and
// removed first; a rerun removes the previous run's results.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "experiment/experiment.h"
#include "scenario/load.h"

namespace skytrack::experiment {
namespace {
namespace fs = std::filesystem;

scenario::Scenario ShortRun() {
  scenario::Scenario s =
      scenario::LoadScenario(std::string(SKYTRACK_SCENARIOS_DIR) + "/two_runners_road.yaml");
  s.frame_count = 8;
  s.events.clear();
  return s;
}

RunOptions Small(std::vector<std::string> trackers) {
  RunOptions o;
  o.trackers = std::move(trackers);
  o.width_px = 96;
  o.height_px = 64;
  o.quiet = true;
  return o;
}

TEST(RunFolder, TheManifestIsWrittenLastAndListsEveryFile) {
  const fs::path out = fs::path(::testing::TempDir()) / "skytrack_run_folder_manifest";
  fs::remove_all(out);
  RunScenario(ShortRun(), Small({"greedy-ekf", "mht-ekf"}), out.string());
  std::ifstream in(out / kRunManifest);
  const nlohmann::json m = nlohmann::json::parse(in);
  EXPECT_EQ(m["complete"], true);
  EXPECT_EQ(m["scenario"], ShortRun().name);
  EXPECT_EQ(m["frames"], 8);
  EXPECT_EQ(m["configurations"], nlohmann::json({"greedy-ekf", "mht-ekf"}));
  for (const auto& f : m["files"]) EXPECT_TRUE(fs::is_regular_file(out / f.get<std::string>())) << f;
  const auto newest = fs::last_write_time(out / kRunManifest);
  for (const auto& f : m["files"])
    EXPECT_LE(fs::last_write_time(out / f.get<std::string>()), newest) << f;
}

TEST(RunFolder, ARerunRemovesThePreviousRunsResults) {
  const fs::path out = fs::path(::testing::TempDir()) / "skytrack_run_folder_rerun";
  fs::remove_all(out);
  RunScenario(ShortRun(), Small({"greedy-ekf", "mht-ekf"}), out.string());
  ASSERT_TRUE(fs::exists(out / "tracks" / "mht-ekf.txt"));
  RunScenario(ShortRun(), Small({"greedy-ekf"}), out.string());
  EXPECT_FALSE(fs::exists(out / "tracks" / "mht-ekf.txt")) << "a previous run's track file stayed";
  std::ifstream in(out / kRunManifest);
  EXPECT_EQ(nlohmann::json::parse(in)["configurations"], nlohmann::json({"greedy-ekf"}));
}

// A rerun that fails part-way leaves a folder without run.json: visibly incomplete.
TEST(RunFolder, AFailedRerunLeavesNoManifest) {
  const fs::path out = fs::path(::testing::TempDir()) / "skytrack_run_folder_failed";
  fs::remove_all(out);
  RunScenario(ShortRun(), Small({"greedy-ekf"}), out.string());
  ASSERT_TRUE(fs::exists(out / kRunManifest));
  fs::remove(out / "sequence" / "metadata.csv");
  fs::create_directories(out / "sequence" / "metadata.csv");  // the simulator cannot replace it
  EXPECT_THROW(RunScenario(ShortRun(), Small({"greedy-ekf"}), out.string()), InputError);
  EXPECT_FALSE(fs::exists(out / kRunManifest));
  EXPECT_FALSE(fs::exists(out / "scores.json"));
  EXPECT_FALSE(fs::exists(out / "sequence" / "seqinfo.ini"));
}

}  // namespace
}  // namespace skytrack::experiment
