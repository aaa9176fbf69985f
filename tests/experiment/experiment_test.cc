#include "experiment/experiment.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "eval/evaluate.h"
#include "tests/common/error_of.h"

namespace skytrack::experiment {
namespace {

// A report with one configuration whose tracker output is the ground truth itself (all scores 1)
// or nothing at all (all scores 0).
RunReport MakeReport(bool perfect) {
  eval::SequenceInput in;
  in.name = "cfg";
  for (int f = 1; f <= 20; ++f) {
    in.gt.push_back({f, 1, {10.0 + f, 20, 30, 60}, true, 1, 1.0});
    in.gt.push_back({f, 2, {200.0 - f, 40, 30, 60}, true, 1, 1.0});
    if (perfect) {
      in.tracks.push_back({f, 7, {10.0 + f, 20, 30, 60}, 1});
      in.tracks.push_back({f, 8, {200.0 - f, 40, 30, 60}, 1});
    }
  }
  RunReport r;
  r.scenario_name = "toy";
  ConfigurationResult c;
  c.configuration = "greedy-ekf";
  c.metrics = eval::EvaluateSequence(in);
  r.results.push_back(c);
  return r;
}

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

TEST(Scores, JsonHoldsEveryConfigurationWithItsMetrics) {
  const RunReport r = MakeReport(true);
  const nlohmann::json j = ScoresToJson(r);
  EXPECT_EQ(j["scenario"], "toy");
  for (const char* k : {"EAO_oUID", "EAO_aUID", "HOTA", "IDF1", "MOTA", "IDSW"})
    EXPECT_TRUE(j["configurations"]["greedy-ekf"].contains(k)) << k;
  EXPECT_DOUBLE_EQ(j["configurations"]["greedy-ekf"]["IDF1"].get<double>(), 1.0);
}

TEST(Run, UnknownTrackerIsAnErrorListingTheValidNamesBeforeAnythingRuns) {
  RunOptions o;
  o.trackers = {"mht-ekf", "bogus"};
  try {
    RunScenario(scenario::Scenario{}, o, "/nonexistent/never-created");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "error: --trackers: bogus: unknown tracker configuration; valid names: greedy-ekf, "
                 "mht-ekf, mht-ekf-ssd, mht-geoekf-ssd");
  }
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

}  // namespace
}  // namespace skytrack::experiment
