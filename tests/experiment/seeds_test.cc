// Several scenario seeds per comparison: the seed list, the mean with its 95 % interval, and the
// summary a seeds run writes (experiment/seeds.h).
#include "experiment/seeds.h"

#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "experiment/regress.h"
#include "tests/common/error_of.h"

namespace skytrack::experiment {
namespace {

using skytrack::testing::ErrorOf;

TEST(Seeds, ListsAndRangesAreReadInTheOrderGiven) {
  EXPECT_EQ(ParseSeeds("1-5"), (std::vector<uint64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(ParseSeeds("7,3,10-11"), (std::vector<uint64_t>{7, 3, 10, 11}));
  EXPECT_EQ(ParseSeeds("0"), (std::vector<uint64_t>{0}));
  EXPECT_EQ(ParseSeeds("9223372036854775807"), (std::vector<uint64_t>{9223372036854775807ull}));
}

TEST(Seeds, TheCanonicalTextReadsBackToTheSameList) {
  for (const char* text : {"1-5", "1-3,7", "4,2,9-10", "0"})
    EXPECT_EQ(ParseSeeds(SeedsToString(ParseSeeds(text))), ParseSeeds(text)) << text;
  EXPECT_EQ(SeedsToString({1, 2, 3, 7}), "1-3,7");
}

TEST(Seeds, EveryBadListNamesTheFieldTheValueAndTheRule) {
  EXPECT_EQ(ErrorOf([] { ParseSeeds(""); }), "error: --seeds: an empty seed list (e.g. 1-10 or 1,3,5)");
  EXPECT_EQ(ErrorOf([] { ParseSeeds("5-1"); }), "error: --seeds: 5-1: range '5-1': A-B needs A <= B");
  EXPECT_EQ(ErrorOf([] { ParseSeeds("1,2,1"); }), "error: --seeds: 1,2,1: seed 1 given twice");
  EXPECT_NE(ErrorOf([] { ParseSeeds("1,,2"); }).find("not a seed: ''"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseSeeds("-3"); }).find("not a seed: ''"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseSeeds("1-x"); }).find("not a seed: 'x'"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseSeeds("9223372036854775808"); }).find("out of range"), std::string::npos);
  EXPECT_EQ(ErrorOf([] { ParseSeeds("1-1000000"); }), "error: --seeds: 1-1000000: at most 1000 seeds in all");
  EXPECT_EQ(ErrorOf([] { ParseSeeds("2", "--search-seeds"); }), "");
}

TEST(SeedStats, StudentTMatchesItsTableAndTendsToTheNormal) {
  EXPECT_NEAR(StudentT975(1), 12.7062, 1e-4);
  EXPECT_NEAR(StudentT975(4), 2.7764, 1e-4);
  EXPECT_NEAR(StudentT975(9), 2.2622, 1e-4);
  EXPECT_NEAR(StudentT975(40), 2.0211, 1e-4);
  EXPECT_NEAR(StudentT975(50), 2.0086, 2e-3);  // tabulated 2.0086
  EXPECT_NEAR(StudentT975(1000000), 1.96, 1e-3);
  for (int df = 1; df < 300; ++df) EXPECT_GT(StudentT975(df), StudentT975(df + 1)) << df;
}

TEST(SeedStats, MeanSdAndIntervalOfTheMean) {
  const SeedStats s = Summarise({0.5, 0.6, 0.7, 0.8});
  EXPECT_EQ(s.n, 4);
  EXPECT_NEAR(s.mean, 0.65, 1e-12);
  EXPECT_NEAR(s.sd, std::sqrt(0.05 / 3), 1e-12);
  EXPECT_NEAR(s.ci95, 3.1824 * std::sqrt(0.05 / 3) / 2, 1e-9);
  EXPECT_DOUBLE_EQ(s.min, 0.5);
  EXPECT_DOUBLE_EQ(s.max, 0.8);
  const SeedStats one = Summarise({0.3});
  EXPECT_DOUBLE_EQ(one.mean, 0.3);
  EXPECT_DOUBLE_EQ(one.ci95, 0);  // one seed: no interval
  EXPECT_NEAR(Summarise({0.4, 0.4, 0.4}).ci95, 0, 1e-12);
}

SeedRunReport TwoSeeds() {
  SeedRunReport r;
  r.scenario_name = "toy";
  r.frames = 10;
  r.width_px = 64;
  r.height_px = 48;
  r.seeds = {3, 4};
  r.configurations = {"mht-ekf"};
  for (const std::string& k : SeedMetrics())
    if (k != kClosedLoopMetric) r.values["mht-ekf"][k] = {0.2, 0.4};
  return r;
}

TEST(SeedScores, TheSummaryHoldsEachMetricsSeedValuesMeanAndInterval) {
  const nlohmann::json j = SeedScoresToJson(TwoSeeds());
  EXPECT_EQ(j["seeds"], nlohmann::json({3, 4}));
  const nlohmann::json& idf1 = j["configurations"]["mht-ekf"]["IDF1"];
  EXPECT_NEAR(idf1["mean"].get<double>(), 0.3, 1e-12);
  EXPECT_NEAR(idf1["ci95"].get<double>(), 12.7062 * std::sqrt(0.02) / std::sqrt(2.0), 1e-9);
  EXPECT_EQ(idf1["values"], nlohmann::json({0.2, 0.4}));
  EXPECT_TRUE(j["configurations"]["mht-ekf"].contains("IDSW"));
  EXPECT_FALSE(j["configurations"]["mht-ekf"].contains(kClosedLoopMetric));  // open loop
}

TEST(SeedScores, TheTableGivesEachScoreAsMeanAndInterval) {
  std::ostringstream out;
  PrintSeedTable(out, TwoSeeds());
  EXPECT_NE(out.str().find("seeds 3-4 (2): mean +- 95 % interval of the mean"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("0.300 +- 1.271"), std::string::npos) << out.str();
}

TEST(SeedRuns, SeedAndSeedsTogetherAreAnErrorBeforeAnythingRuns) {
  RunOptions o;
  o.seed = 4;
  EXPECT_EQ(ErrorOf([&] { RunSeeds(scenario::Scenario{}, o, {1, 2}, "/nonexistent/never-created"); }),
            "error: --seed: 4: give either --seed or --seeds, not both");
}

}  // namespace
}  // namespace skytrack::experiment
