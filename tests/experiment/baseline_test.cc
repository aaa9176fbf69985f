// The regression's baselines (one run, or several seeds with their 95 % intervals) and the
// floors of the headline figures (experiment/regress.h).
#include "experiment/regress.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "eval/evaluate.h"
#include "tests/common/error_of.h"
#include "tests/experiment/report_fixture.h"

namespace skytrack::experiment {
namespace {

using testing::MakeReport;

nlohmann::json BaselineFrom(const RunReport& r, double margin) {
  return {{"margin", margin}, {"width_px", 64}, {"height_px", 48},
          {"scenarios", {{r.scenario_name, BaselineEntry(r)}}}};
}

TEST(Regression, SameScoresPass) {
  const RunReport r = MakeReport(true);
  EXPECT_TRUE(CompareToBaseline(r, BaselineFrom(r, 0.02)).empty());
}

TEST(Regression, AScoreBelowBaselineByMoreThanTheMarginFails) {
  const RunReport good = MakeReport(true);
  const RunReport bad = MakeReport(false);
  const auto failures = CompareToBaseline(bad, BaselineFrom(good, 0.02));
  ASSERT_EQ(failures.size(), RegressionMetrics().size());
  EXPECT_EQ(failures[0].configuration, "greedy-ekf");
  EXPECT_EQ(failures[0].metric, "EAO_oUID");
  EXPECT_DOUBLE_EQ(failures[0].baseline, 1.0);
  EXPECT_DOUBLE_EQ(failures[0].measured, 0.0);
  EXPECT_NE(failures[0].message.find("below the baseline"), std::string::npos);
}

TEST(Regression, BetterScoresPassAndMarginIsRespected) {
  const RunReport good = MakeReport(true);
  const RunReport bad = MakeReport(false);
  EXPECT_TRUE(CompareToBaseline(good, BaselineFrom(bad, 0.02)).empty());
  EXPECT_TRUE(CompareToBaseline(bad, BaselineFrom(good, 1.0)).empty());
}

TEST(Regression, MissingBaselineEntryIsReported) {
  const RunReport r = MakeReport(true);
  nlohmann::json b = {{"margin", 0.02}, {"width_px", 64}, {"height_px", 48},
                      {"scenarios", nlohmann::json::object()}};
  const auto failures = CompareToBaseline(r, b);
  ASSERT_FALSE(failures.empty());
  EXPECT_NE(failures[0].message.find("no baseline value"), std::string::npos);
}


// ---- The baseline file is checked strictly: file, key path, value, rule ----

std::string BaselineError(const nlohmann::json& b) {
  return skytrack::testing::ErrorOf([&] { ValidateBaseline(b, "baseline.json"); });
}

TEST(Baseline, AStringWhereANumberBelongsNamesFileAndKeyPath) {
  const RunReport r = MakeReport(true);
  nlohmann::json b = BaselineFrom(r, 0.02);
  EXPECT_EQ(BaselineError(b), "");
  b["scenarios"]["toy"]["greedy-ekf"]["HOTA"] = "high";
  EXPECT_EQ(BaselineError(b),
            "baseline.json: error: scenarios.toy.greedy-ekf.HOTA: \"high\": must be a number");
}

TEST(Baseline, EveryLayoutRuleHasItsMessage) {
  const RunReport r = MakeReport(true);
  const nlohmann::json good = BaselineFrom(r, 0.02);
  nlohmann::json b = good;
  b["margin"] = "0.02";
  EXPECT_EQ(BaselineError(b), "baseline.json: error: margin: \"0.02\": must be a number in [0, 1]");
  b = good;
  b["width_px"] = 64.5;
  EXPECT_EQ(BaselineError(b), "baseline.json: error: width_px: 64.5: must be an integer in [16, 8192]");
  b = good;
  b.erase("scenarios");
  EXPECT_EQ(BaselineError(b), "baseline.json: error: scenarios: required key missing from the baseline");
  b = good;
  b["colour"] = 1;
  EXPECT_NE(BaselineError(b).find("colour: unknown key"), std::string::npos);
  b = good;
  b["scenarios"]["toy"]["greedy-ekf"].erase("IDF1");
  EXPECT_EQ(BaselineError(b), "baseline.json: error: scenarios.toy.greedy-ekf.IDF1: required metric missing");
  b = good;
  b["scenarios"]["toy"]["greedy-ekf"] = 3;
  EXPECT_EQ(BaselineError(b), "baseline.json: error: scenarios.toy.greedy-ekf: 3: must be an object of metrics");
  EXPECT_EQ(BaselineError(nlohmann::json::array()),
            "baseline.json: error: (top level): []: must be a JSON object");
}

TEST(Baseline, TheCommittedBaselineIsValid) {
  EXPECT_NO_THROW(ReadBaseline(std::string(SKYTRACK_SOURCE_DIR) + "/tests/scenarios/baseline.json"));
}


// ---- A baseline over several seeds: mean and 95 % interval per metric ----

// A seeds report of one configuration whose every regression metric took `values` over seeds.
SeedRunReport SeedsReport(const std::vector<uint64_t>& seeds, const std::vector<double>& values) {
  SeedRunReport r;
  r.scenario_name = "toy";
  r.seeds = seeds;
  r.configurations = {"greedy-ekf"};
  for (const std::string& k : RegressionMetrics()) r.values["greedy-ekf"][k] = values;
  r.values["greedy-ekf"]["IDSW"] = std::vector<double>(values.size(), 3.0);
  return r;
}

nlohmann::json SeedBaseline(const SeedRunReport& r, double margin) {
  return {{"margin", margin}, {"width_px", 64}, {"height_px", 48}, {"seeds", r.seeds},
          {"scenarios", {{r.scenario_name, SeedBaselineEntry(r)}}}};
}

TEST(SeedRegression, TheEntryHoldsMeanIntervalAndEachSeedsValueButNotIdsw) {
  const nlohmann::json b = SeedBaseline(SeedsReport({1, 2, 3}, {0.5, 0.6, 0.7}), 0.02);
  const nlohmann::json& hota = b["scenarios"]["toy"]["greedy-ekf"]["HOTA"];
  EXPECT_NEAR(hota["mean"].get<double>(), 0.6, 1e-12);
  EXPECT_NEAR(hota["ci95"].get<double>(), 4.3027 * 0.1 / std::sqrt(3.0), 1e-9);
  EXPECT_EQ(hota["values"].size(), 3u);
  EXPECT_FALSE(b["scenarios"]["toy"]["greedy-ekf"].contains("IDSW"));
  EXPECT_EQ(skytrack::testing::ErrorOf([&] { ValidateBaseline(b, "b.json"); }), "");
}

TEST(SeedRegression, AMeanDropInsideTheBaselinesIntervalPassesOutsideItFails) {
  // Baseline mean 0.6 with ci95 0.248; margin 0.02.
  const nlohmann::json b = SeedBaseline(SeedsReport({1, 2, 3}, {0.5, 0.6, 0.7}), 0.02);
  EXPECT_TRUE(CompareSeedsToBaseline(SeedsReport({1, 2, 3}, {0.4, 0.4, 0.4}), b).empty());
  const auto failures = CompareSeedsToBaseline(SeedsReport({1, 2, 3}, {0.3, 0.3, 0.3}), b);
  ASSERT_EQ(failures.size(), RegressionMetrics().size());
  EXPECT_NEAR(failures[0].baseline, 0.6, 1e-12);
  EXPECT_NEAR(failures[0].measured, 0.3, 1e-12);
  EXPECT_NE(failures[0].message.find("over seeds 1-3"), std::string::npos) << failures[0].message;
  EXPECT_NE(failures[0].message.find("95 % interval 0.2484"), std::string::npos) << failures[0].message;
}

TEST(SeedRegression, WithoutSpreadTheMarginStillAllowsNoise) {
  const nlohmann::json b = SeedBaseline(SeedsReport({4, 5}, {0.6, 0.6}), 0.02);
  EXPECT_TRUE(CompareSeedsToBaseline(SeedsReport({4, 5}, {0.59, 0.59}), b).empty());
  EXPECT_FALSE(CompareSeedsToBaseline(SeedsReport({4, 5}, {0.55, 0.55}), b).empty());
}

TEST(SeedRegression, OtherSeedsThanTheBaselinesAreAnError) {
  const nlohmann::json b = SeedBaseline(SeedsReport({1, 2, 3}, {0.5, 0.6, 0.7}), 0.02);
  EXPECT_EQ(skytrack::testing::ErrorOf([&] { CompareSeedsToBaseline(SeedsReport({1, 2}, {0.5, 0.6}), b); }),
            "skytrack regress: error: the run's seeds 1-2 are not the baseline's");
}

TEST(SeedRegression, EveryLayoutRuleOfASeededBaselineHasItsMessage) {
  const nlohmann::json good = SeedBaseline(SeedsReport({1, 2, 3}, {0.5, 0.6, 0.7}), 0.02);
  const auto error = [](const nlohmann::json& b) {
    return skytrack::testing::ErrorOf([&] { ValidateBaseline(b, "b.json"); });
  };
  nlohmann::json b = good;
  b["seeds"] = {1, 1, 2};
  EXPECT_EQ(error(b), "b.json: error: seeds: [1,1,2]: must be a non-empty array of distinct "
                      "integers >= 0 (the scenario seeds)");
  b = good;
  b["scenarios"]["toy"]["greedy-ekf"]["HOTA"] = 0.6;
  EXPECT_EQ(error(b), "b.json: error: scenarios.toy.greedy-ekf.HOTA: 0.6: must be an object "
                      "{\"mean\", \"ci95\", \"values\"} (the baseline has seeds)");
  b = good;
  b["scenarios"]["toy"]["greedy-ekf"]["HOTA"]["values"] = {0.5, 0.6};
  EXPECT_EQ(error(b), "b.json: error: scenarios.toy.greedy-ekf.HOTA.values: [0.5,0.6]: must be an "
                      "array of one number per seed (3)");
  b = good;
  b["scenarios"]["toy"]["greedy-ekf"]["HOTA"]["mean"] = 0.9;  // edited without its values
  EXPECT_EQ(error(b), "b.json: error: scenarios.toy.greedy-ekf.HOTA.mean: 0.9: must be the mean of "
                      "values (0.600000)");
  b = good;
  b["scenarios"]["toy"]["greedy-ekf"]["HOTA"]["ci95"] = 0.01;
  EXPECT_NE(error(b).find("HOTA.ci95: 0.01: must be the 95 % interval of values' mean"), std::string::npos);
  b = good;
  b["scenarios"]["toy"]["greedy-ekf"]["HOTA"]["median"] = 0.6;
  EXPECT_EQ(error(b), "b.json: error: scenarios.toy.greedy-ekf.HOTA.median: unknown key (expected "
                      "mean, ci95, values)");
}

// ---- Floors: the headline figures a change may not lose, even through --update ----

nlohmann::json Floors(double floor) {
  return {{"about", "test"}, {"scenarios", {{"toy", {{"greedy-ekf", {{"EAO_oUID", floor}}}}}}}};
}

TEST(Floors, AScoreBelowItsFloorFailsNamingTheFileAndAtOrAboveItPasses) {
  const MeasuredScores m = {{"greedy-ekf", {{"EAO_oUID", 0.45}, {"HOTA", 0.5}}}};
  EXPECT_TRUE(CheckFloors("toy", m, Floors(0.45), "floors.json").empty());
  const auto f = CheckFloors("toy", m, Floors(0.4464), "floors.json");
  EXPECT_TRUE(f.empty());
  const auto g = CheckFloors("toy", m, Floors(0.5045), "floors.json");
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].metric, "EAO_oUID");
  EXPECT_EQ(g[0].message, "0.4500 is below its floor 0.5045 (floors.json): a headline figure fell; "
                          "fix the change or say so and lower the floor on purpose");
}

TEST(Floors, AFloorOfAConfigurationNotMeasuredFailsAndOtherScenariosAreNotChecked) {
  const MeasuredScores m = {{"mht-ekf", {{"EAO_oUID", 0.9}}}};
  const auto f = CheckFloors("toy", m, Floors(0.1), "floors.json");
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NE(f[0].message.find("was not measured"), std::string::npos);
  EXPECT_TRUE(CheckFloors("other", m, Floors(0.1), "floors.json").empty());
}

TEST(Floors, TheMeasuredScoreOfSeedsIsTheirMean) {
  const MeasuredScores m = ScoresOf(SeedsReport({1, 2}, {0.4, 0.6}));
  EXPECT_NEAR(m.at("greedy-ekf").at("HOTA"), 0.5, 1e-12);
  EXPECT_FALSE(m.at("greedy-ekf").count("IDSW"));
}

TEST(Floors, EveryLayoutRuleHasItsMessage) {
  const auto error = [](const nlohmann::json& f) {
    return skytrack::testing::ErrorOf([&] { ValidateFloors(f, "floors.json"); });
  };
  EXPECT_EQ(error(Floors(0.3)), "");
  EXPECT_EQ(error(Floors(1.3)), "floors.json: error: scenarios.toy.greedy-ekf.EAO_oUID: 1.3: must be a "
                                "number in [0, 1]");
  nlohmann::json f = Floors(0.3);
  f["scenarios"]["toy"]["greedy-ekf"]["IDSW"] = 0;
  EXPECT_NE(error(f).find("greedy-ekf.IDSW: unknown metric"), std::string::npos);
  f = Floors(0.3);
  f["margin"] = 0.1;
  EXPECT_EQ(error(f), "floors.json: error: margin: unknown key (expected about, scenarios, breaking_points)");
  f = Floors(0.3);
  f["breaking_points"] = {{"walker_gap", {{"parameter", "gap_frames"}, {"target", "IDSW<=0"},
                                          {"configurations", {{"mht-ekf", "nine"}}}}}};
  EXPECT_EQ(error(f), "floors.json: error: breaking_points.walker_gap.configurations.mht-ekf: \"nine\": "
                      "must be a number");
  f["breaking_points"]["walker_gap"].erase("target");
  EXPECT_EQ(error(f), "floors.json: error: breaking_points.walker_gap.target: must be a non-empty string");
}

TEST(Floors, TheCommittedFloorsAreValid) {
  EXPECT_NO_THROW(ReadFloors(std::string(SKYTRACK_SOURCE_DIR) + "/tests/scenarios/floors.json"));
}

}  // namespace
}  // namespace skytrack::experiment
