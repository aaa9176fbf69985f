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


}  // namespace
}  // namespace skytrack::experiment
