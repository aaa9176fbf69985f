// The scenario regression end to end on a short run: it checks the configurations the baseline
// holds, reports a registered configuration the baseline lacks (not a failure), and --update
// adds it while keeping every other entry. Its own executable: it registers a configuration.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "experiment/experiment.h"
#include "experiment/regress.h"
#include "scenario/load.h"
#include "tracker/configurations.h"

namespace skytrack::experiment {
namespace {
namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("skytrack_regress_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// The shipped default scenario, cut to a few frames.
scenario::Scenario ShortScenario() {
  scenario::Scenario s =
      scenario::LoadScenario(std::string(SKYTRACK_SCENARIOS_DIR) + "/three_walkers_field.yaml");
  s.frame_count = 12;
  s.events.clear();  // they start after frame 12
  return s;
}

nlohmann::json ReadJsonFile(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(Regress, AConfigurationMissingFromTheBaselineIsReportedNotFailedAndUpdateAddsIt) {
  const fs::path dir = Fresh("extra");
  const std::string baseline = (dir / "baseline.json").string();
  const std::vector<scenario::Scenario> scenarios = {ShortScenario()};
  RegressOptions o;
  o.baseline_path = baseline;
  o.out_dir = (dir / "runs").string();
  o.quiet = true;

  // A fresh baseline of the built-in configurations, plus an entry of a scenario not run here.
  o.update = true;
  o.width_px = 96;
  o.height_px = 64;
  Regress(scenarios, o);
  nlohmann::json written = ReadJsonFile(baseline);
  const std::string name = scenarios[0].name;
  const size_t builtin = tracker::ListConfigurations().size();
  ASSERT_EQ(written["scenarios"][name].size(), builtin);
  written["scenarios"]["elsewhere"] = written["scenarios"][name];
  std::ofstream(baseline) << written.dump(2) << '\n';

  const std::string extra = "greedy-ekf-again";
  tracker::RegisterConfiguration(
      {extra, "greedy-ekf registered again by regress_test", "greedy", "pixel-ekf", "", {}});

  // Check: the baseline's configurations pass; the new one is reported and not run.
  RegressOptions check = o;
  check.update = false;
  check.width_px.reset();
  check.height_px.reset();
  const RegressResult r = Regress(scenarios, check);
  EXPECT_TRUE(r.failures.empty()) << r.failures.front().configuration << ": " << r.failures.front().message;
  ASSERT_EQ(r.not_in_baseline.size(), 1u);
  EXPECT_EQ(r.not_in_baseline[0].first, name);
  EXPECT_EQ(r.not_in_baseline[0].second, extra);
  ASSERT_EQ(r.reports.size(), 1u);
  EXPECT_EQ(r.reports[0].results.size(), builtin);
  EXPECT_EQ(r.reports[0].width_px, 96);

  // Update: the new configuration is added, the others are the same, other scenarios kept.
  RegressOptions update = check;
  update.update = true;
  Regress(scenarios, update);
  const nlohmann::json after = ReadJsonFile(baseline);
  ASSERT_TRUE(after["scenarios"][name].contains(extra));
  EXPECT_EQ(after["scenarios"][name].size(), builtin + 1);
  for (const auto& [config, metrics] : written["scenarios"][name].items())
    EXPECT_EQ(after["scenarios"][name][config], metrics) << config;
  EXPECT_EQ(after["scenarios"]["elsewhere"], written["scenarios"]["elsewhere"]);
  EXPECT_EQ(after["width_px"], 96);
  EXPECT_EQ(after["scenarios"][name][extra], after["scenarios"][name]["greedy-ekf"]);

  // And a check after the update runs it too, with nothing left to report.
  const RegressResult again = Regress(scenarios, check);
  EXPECT_TRUE(again.failures.empty());
  EXPECT_TRUE(again.not_in_baseline.empty());
  EXPECT_EQ(again.reports[0].results.size(), builtin + 1);
}

TEST(Regress, ABaselineConfigurationThatIsNotRegisteredFailsWithoutRunningAnything) {
  const fs::path dir = Fresh("unregistered");
  const fs::path baseline = dir / "baseline.json";
  std::ofstream(baseline) << R"({"margin": 0.02, "width_px": 96, "height_px": 64, "scenarios":
    {"three_walkers_field": {"retired-tracker": {"EAO_oUID": 0.1, "EAO_aUID": 0.1, "HOTA": 0.1,
     "IDF1": 0.1, "MOTA": 0.1}}}})";
  RegressOptions o;
  o.baseline_path = baseline.string();
  o.out_dir = (dir / "runs").string();
  o.quiet = true;
  const RegressResult r = Regress({ShortScenario()}, o);
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_EQ(r.failures[0].configuration, "retired-tracker");
  EXPECT_EQ(r.failures[0].message, "in the baseline but not a registered configuration");
  EXPECT_TRUE(r.reports.empty());
}

std::string FileText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Regress, SeedsAreRecordedAndCheckedAndAFloorThatFellWritesNothing) {
  const fs::path dir = Fresh("seeds");
  const std::string baseline = (dir / "baseline.json").string();
  const std::vector<scenario::Scenario> scenarios = {ShortScenario()};
  const std::string name = scenarios[0].name;
  RegressOptions o;
  o.baseline_path = baseline;
  o.out_dir = (dir / "runs").string();
  o.quiet = true;
  o.update = true;
  o.width_px = 96;
  o.height_px = 64;
  o.seeds = {1, 2};

  // A floor no configuration can reach: the update fails and writes nothing.
  const fs::path floors = dir / "floors.json";
  std::ofstream(floors) << R"({"about": "t", "scenarios": {")" << name
                        << R"(": {"greedy-ekf": {"HOTA": 1.0}}}})";
  o.floors_path = floors.string();
  const RegressResult fell = Regress(scenarios, o);
  ASSERT_EQ(fell.failures.size(), 1u);
  EXPECT_EQ(fell.failures[0].metric, "HOTA");
  EXPECT_NE(fell.failures[0].message.find("below its floor 1.0000"), std::string::npos) << fell.failures[0].message;
  EXPECT_FALSE(fs::exists(baseline)) << "a floor that fell stops the update";

  // Without it the baseline records both seeds: each metric's values, mean and interval.
  o.floors_path.clear();
  const RegressResult written = Regress(scenarios, o);
  ASSERT_TRUE(written.failures.empty());
  const nlohmann::json b = ReadJsonFile(baseline);
  EXPECT_EQ(b["seeds"], nlohmann::json({1, 2}));
  EXPECT_EQ(b["scenarios"][name]["greedy-ekf"]["IDF1"]["values"].size(), 2u);
  ASSERT_EQ(written.seed_reports.size(), 1u);
  EXPECT_TRUE(written.reports.empty());

  // Seed 2 of the regression is byte for byte `run --seed 2`.
  RunOptions single;
  single.trackers = {"greedy-ekf"};
  single.width_px = 96;
  single.height_px = 64;
  single.quiet = true;
  single.seed = 2;
  RunScenario(scenarios[0], single, (dir / "single").string());
  EXPECT_EQ(FileText(dir / "single" / "tracks" / "greedy-ekf.txt"),
            FileText(dir / "runs" / name / "seeds" / "2" / "tracks" / "greedy-ekf.txt"));
  EXPECT_EQ(FileText(dir / "single" / "sequence" / "det" / "det.txt"),
            FileText(dir / "runs" / name / "seeds" / "2" / "sequence" / "det" / "det.txt"));
  EXPECT_NE(FileText(dir / "single" / "sequence" / "det" / "det.txt"),
            FileText(dir / "runs" / name / "seeds" / "1" / "sequence" / "det" / "det.txt"))
      << "another seed is another draw of the detections";

  // A check runs the baseline's seeds and passes; reachable floors pass too.
  RegressOptions check;
  check.baseline_path = baseline;
  check.out_dir = o.out_dir;
  check.quiet = true;
  std::ofstream(floors) << R"({"scenarios": {")" << name << R"(": {"greedy-ekf": {"HOTA": 0}}}})";
  check.floors_path = floors.string();
  const RegressResult r = Regress(scenarios, check);
  EXPECT_TRUE(r.failures.empty()) << r.failures.front().message;
  ASSERT_EQ(r.seed_reports.size(), 1u);
  EXPECT_EQ(r.seed_reports[0].runs.size(), 2u);

  // --seeds is for --update only: a check runs the baseline's own.
  check.seeds = {3};
  EXPECT_THROW(Regress(scenarios, check), InputError);
}

}  // namespace
}  // namespace skytrack::experiment
