// A run's folder tells a complete run from an interrupted one: run.json is written last and
// removed first; a rerun removes the previous run's results.
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/mot_io.h"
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

// scores.json holds, per configuration, the per-class scores (the tracks carry the detections'
// class in column 8) and a scorecard entry for every row of sequence/events.csv.
TEST(RunFolder, ScoresHoldPerClassScoresAndTheScorecardOfEveryEvent) {
  const fs::path out = fs::path(::testing::TempDir()) / "skytrack_run_folder_scorecard";
  fs::remove_all(out);
  scenario::Scenario s =
      scenario::LoadScenario(std::string(SKYTRACK_SCENARIOS_DIR) + "/three_walkers_field.yaml");
  s.frame_count = 12;
  s.events.clear();
  scenario::EventSpec gap;
  gap.kind = scenario::EventKind::kDetectionGap;
  gap.first_frame = 4;
  gap.last_frame = 5;
  gap.entities = {"black_shirt"};
  s.events.push_back(gap);
  RunOptions o = Small({"greedy-ekf"});
  o.width_px = 640;  // people ~11 px tall: detected and tracked
  o.height_px = 360;
  const RunReport report = RunScenario(s, o, out.string());
  std::ifstream in(out / "scores.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& m = j["configurations"]["greedy-ekf"];
  EXPECT_EQ(m["per_class"]["tracks_have_classes"], true);
  EXPECT_TRUE(m["per_class"]["classes"].contains("pedestrian")) << m["per_class"].dump();
  const std::vector<EventRecord> events = ReadEvents((out / "sequence" / "events.csv").string());
  ASSERT_EQ(m["scorecard"]["events"].size(), events.size());
  bool gap_scored = false;
  for (const auto& e : m["scorecard"]["events"])
    gap_scored = gap_scored || (e["kind"] == "detection_gap" && e["first_frame"] == 4 &&
                                e["entities"] == nlohmann::json({1}));
  EXPECT_TRUE(gap_scored) << m["scorecard"]["events"].dump();
  EXPECT_EQ(report.results[0].scorecard.events.size(), events.size());
  // Every track has a class (each has detections), the same on all its rows.
  std::map<int, int> class_of;
  for (const TrackBox& t : ReadTracks((out / "tracks" / "greedy-ekf.txt").string())) {
    EXPECT_GE(t.class_id, 1) << "frame " << t.frame << " id " << t.id;
    EXPECT_EQ(class_of.emplace(t.id, t.class_id).first->second, t.class_id) << "id " << t.id;
  }
  EXPECT_FALSE(class_of.empty());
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
