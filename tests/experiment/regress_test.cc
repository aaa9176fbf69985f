// The scenario regression end to end on a short run: it checks the configurations the baseline
// holds, reports a registered configuration the baseline lacks (not a failure), and --update
// adds it while keeping every other entry. Its own executable: it registers a configuration.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "experiment/experiment.h"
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

}  // namespace
}  // namespace skytrack::experiment
