// Breaking points apart from the simulator: the target expression, and the bisection on
// constructed monotone pass/fail functions with known thresholds.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "experiment/search.h"
#include "tests/common/error_of.h"

namespace skytrack::experiment {
namespace {

std::string ErrorOf(const std::string& text) {
  return skytrack::testing::ErrorOf([&] { ParseTarget(text); });
}

TEST(Target, ReadsMetricOperatorAndThreshold) {
  Target t = ParseTarget("IDSW<=0");
  EXPECT_EQ(t.metric, "IDSW");
  EXPECT_EQ(t.op, Target::Op::kLessEqual);
  EXPECT_EQ(t.threshold, 0);
  EXPECT_TRUE(t.Met(0));
  EXPECT_FALSE(t.Met(0.34));

  t = ParseTarget(" IDF1 >= 0.6 ");
  EXPECT_EQ(t.metric, "IDF1");
  EXPECT_EQ(t.op, Target::Op::kGreaterEqual);
  EXPECT_TRUE(t.Met(0.6));
  EXPECT_FALSE(t.Met(0.59));
  EXPECT_EQ(t.Text(), "IDF1>=0.6");

  // A nested field (a scorecard's, later) is named by its keys joined with '.'.
  t = ParseTarget("scorecard.kinds.detection_gap.identity_kept>=0.9");
  EXPECT_EQ(t.metric, "scorecard.kinds.detection_gap.identity_kept");
  EXPECT_EQ(ParseTarget("HOTA>0.5").op, Target::Op::kGreater);
  EXPECT_FALSE(ParseTarget("HOTA>0.5").Met(0.5));
  EXPECT_EQ(ParseTarget("MOTA<-0.5").threshold, -0.5);
  EXPECT_TRUE(ParseTarget("MOTA<-0.5").Met(-1));
}

TEST(Target, AnythingElseIsABadInputNamingTheOption) {
  EXPECT_NE(ErrorOf("IDF1").find("error: --target: IDF1: must be METRIC OP NUMBER"), std::string::npos)
      << ErrorOf("IDF1");
  EXPECT_NE(ErrorOf("IDF1>=").find("the threshold is not a finite number"), std::string::npos);
  EXPECT_NE(ErrorOf("IDF1>=abc").find("the threshold is not a finite number"), std::string::npos);
  EXPECT_NE(ErrorOf(">=0.5").find("must be METRIC OP NUMBER"), std::string::npos);
  EXPECT_NE(ErrorOf("ID F1>=0.5").find("may hold letters, digits"), std::string::npos);
  EXPECT_NE(ErrorOf("IDF1=>0.5").find("--target"), std::string::npos);
}

int MaxProbes(size_t count) {
  return 2 + static_cast<int>(std::ceil(std::log2(static_cast<double>(count))));
}

// pass(i) = i <= threshold: passing low, failing from threshold + 1.
TEST(Bisection, FindsAKnownThresholdPassingLow) {
  for (size_t count : {1, 2, 3, 7, 60, 1000}) {
    for (long threshold = -1; threshold < static_cast<long>(count); ++threshold) {
      int calls = 0;
      const Bisection b = Bisect(count, [&](size_t i) {
        ++calls;
        return static_cast<long>(i) <= threshold;
      });
      ASSERT_TRUE(b.Done());
      EXPECT_LE(calls, MaxProbes(count)) << count << " " << threshold;
      EXPECT_EQ(static_cast<int>(b.probes().size()), calls) << "each index probed once";
      if (threshold < 0) {
        EXPECT_EQ(b.outcome(), Bisection::Outcome::kAllFail);
        EXPECT_EQ(b.first_fail(), 0u);
      } else if (threshold == static_cast<long>(count) - 1) {
        EXPECT_EQ(b.outcome(), Bisection::Outcome::kAllPass);
        EXPECT_EQ(b.last_pass(), count - 1);
      } else {
        ASSERT_EQ(b.outcome(), Bisection::Outcome::kBoundary) << count << " " << threshold;
        EXPECT_TRUE(b.passes_low());
        EXPECT_EQ(b.last_pass(), static_cast<size_t>(threshold));
        EXPECT_EQ(b.first_fail(), static_cast<size_t>(threshold) + 1);
      }
    }
  }
}

// pass(i) = i >= threshold: failing low (e.g. colours too close), passing from threshold.
TEST(Bisection, FindsAKnownThresholdPassingHigh) {
  const size_t count = 101;
  for (size_t threshold = 1; threshold < count; ++threshold) {
    const Bisection b = Bisect(count, [&](size_t i) { return i >= threshold; });
    ASSERT_EQ(b.outcome(), Bisection::Outcome::kBoundary);
    EXPECT_FALSE(b.passes_low());
    EXPECT_EQ(b.last_pass(), threshold);
    EXPECT_EQ(b.first_fail(), threshold - 1);
    EXPECT_LE(static_cast<int>(b.probes().size()), MaxProbes(count));
  }
}

TEST(Bisection, AsksForBothEndsFirstThenOneMiddleAtATime) {
  Bisection b(11);
  EXPECT_EQ(b.Pending(), (std::vector<size_t>{0, 10}));
  b.Record(10, false);
  EXPECT_EQ(b.Pending(), (std::vector<size_t>{0}));
  EXPECT_THROW(b.Record(5, true), std::invalid_argument);  // not asked for
  b.Record(0, true);
  EXPECT_EQ(b.Pending(), (std::vector<size_t>{5}));
  b.Record(5, true);
  EXPECT_EQ(b.Pending(), (std::vector<size_t>{7}));
  b.Record(7, false);
  EXPECT_EQ(b.Pending(), (std::vector<size_t>{6}));
  b.Record(6, false);
  EXPECT_TRUE(b.Done());
  EXPECT_TRUE(b.Pending().empty());
  EXPECT_EQ(b.last_pass(), 5u);
  EXPECT_EQ(b.first_fail(), 6u);
}

TEST(Bisection, OneValueIsDecidedByOneProbe) {
  const Bisection pass = Bisect(1, [](size_t) { return true; });
  EXPECT_EQ(pass.outcome(), Bisection::Outcome::kAllPass);
  EXPECT_EQ(pass.probes().size(), 1u);
  const Bisection fail = Bisect(1, [](size_t) { return false; });
  EXPECT_EQ(fail.outcome(), Bisection::Outcome::kAllFail);
  EXPECT_THROW(Bisection(0), std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::experiment
