#include "experiment/experiment.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "eval/evaluate.h"
#include "tests/common/error_of.h"
#include "tests/experiment/report_fixture.h"

namespace skytrack::experiment {
namespace {

using testing::MakeReport;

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
                 "mht-ekf, mht-ekf-ssd, mht-geoekf-ssd, mht-geoekf-ssd-adaptive");
  }
}


}  // namespace
}  // namespace skytrack::experiment
