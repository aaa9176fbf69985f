// EAO with original-UID and any-UID credit, and its length interval, on hand-computed cases.
#include <gtest/gtest.h>

#include "eval/eao.h"
#include "eval/evaluate.h"
#include "tests/eval/test_util.h"

namespace skytrack::eval {
namespace {

using testing::Evaluate;
using testing::Gt;
using testing::Tr;

TEST(EaoCredits, TrackerIdSwitchKeepsCreditOnlyUnderAnyUid) {
  // One gt over 4 frames; tracker id 1 follows it in frames 1-2, id 2 in frames 3-4.
  const auto m = Evaluate({Gt(1, 1, 0), Gt(2, 1, 0), Gt(3, 1, 0), Gt(4, 1, 0)},
                          {Tr(1, 1, 0, 1.0), Tr(2, 1, 0, 0.8), Tr(3, 2, 0, 0.6), Tr(4, 2, 0, 0.9)});
  ASSERT_EQ(m.eao_credits.size(), 1u);
  EXPECT_EQ(m.eao_credits[0].ouid, (std::vector<double>{1.0, 0.8, 0.0, 0.0}));
  EXPECT_EQ(m.eao_credits[0].auid, (std::vector<double>{1.0, 0.8, 0.6, 0.9}));
  // One length only: the interval is [1, max L] = [1, 4].
  EXPECT_EQ(m.eao.n_lo, 1);
  EXPECT_EQ(m.eao.n_hi, 4);
  // Phi_o = 1, 0.9, 1.8/3, 1.8/4; Phi_a = 1, 0.9, 2.4/3, 3.3/4.
  ASSERT_EQ(m.eao.curve_ouid.size(), 4u);
  EXPECT_NEAR(m.eao.curve_ouid[2], 0.6, 1e-15);
  EXPECT_NEAR(m.eao.curve_auid[3], 0.825, 1e-15);
  EXPECT_NEAR(m.eao.eao_ouid, (1.0 + 0.9 + 0.6 + 0.45) / 4, 1e-15);
  EXPECT_NEAR(m.eao.eao_auid, (1.0 + 0.9 + 0.8 + 0.825) / 4, 1e-15);
}

TEST(EaoCredits, AnyUidRefusesATrackerIdThatTouchedAnotherGt) {
  // g1 at x=0 and g2 at x=100, frames 1-4. A: g1, g1, g2, g1. B: g2, g2, -, g2. C: -, -, g1, -.
  const auto m = Evaluate(
      {Gt(1, 1, 0), Gt(1, 2, 100), Gt(2, 1, 0), Gt(2, 2, 100), Gt(3, 1, 0), Gt(3, 2, 100),
       Gt(4, 1, 0), Gt(4, 2, 100)},
      {Tr(1, 10, 0, 1.0), Tr(1, 11, 100, 1.0), Tr(2, 10, 0, 0.8), Tr(2, 11, 100, 0.8),
       Tr(3, 12, 0, 0.6), Tr(3, 10, 100, 0.9), Tr(4, 10, 0, 0.7), Tr(4, 11, 100, 0.5)});
  ASSERT_EQ(m.eao_credits.size(), 2u);
  // oUID: A owns g1 (credited again in frame 4), B owns g2; C and A-on-g2 earn nothing.
  EXPECT_EQ(m.eao_credits[0].ouid, (std::vector<double>{1.0, 0.8, 0.0, 0.7}));
  EXPECT_EQ(m.eao_credits[1].ouid, (std::vector<double>{1.0, 0.8, 0.0, 0.5}));
  // aUID: C is credited on g1; A is refused on g2 (it had g1) and afterwards on g1 (it had g2).
  EXPECT_EQ(m.eao_credits[0].auid, (std::vector<double>{1.0, 0.8, 0.6, 0.0}));
  EXPECT_EQ(m.eao_credits[1].auid, (std::vector<double>{1.0, 0.8, 0.0, 0.5}));
  EXPECT_NEAR(m.eao.eao_ouid, (1.0 + 0.9 + 0.6 + 0.6) / 4, 1e-15);
  EXPECT_NEAR(m.eao.eao_auid, (1.0 + 0.9 + 0.7 + 0.5875) / 4, 1e-15);
}

TEST(EaoCredits, PerFrameMatchMaximisesTotalIouNotGreedy) {
  // g1 spans x 0..10, g2 x 1..11. Tracker a (x 0.3..10.3): IoU 97/103 with g1, 93/107 with g2;
  // tracker b (x -2..8): 80/120 with g1, 70/130 with g2. Greedy takes a-g1 first (total 1.480);
  // the optimum is a-g2 + b-g1 (total 1.536).
  TrackBox a, b;
  a.frame = b.frame = 1;
  a.id = 20;
  b.id = 21;
  a.box = {0.3, 0, 10, 10};
  b.box = {-2, 0, 10, 10};
  const auto m = Evaluate({Gt(1, 1, 0), Gt(1, 2, 1)}, {a, b});
  EXPECT_NEAR(m.eao_credits[0].ouid[0], 80.0 / 120.0, 1e-12);
  EXPECT_NEAR(m.eao_credits[1].ouid[0], 93.0 / 107.0, 1e-12);
}

TEST(EaoCurve, IsTheMeanOverTracksLongEnough) {
  std::vector<EaoCredits> c(2);
  c[0].ouid = c[0].auid = {1.0, 0.5, 0.0};
  c[1].ouid = c[1].auid = {0.5};
  const EaoResult r = ComputeEao(c);
  ASSERT_EQ(r.curve_ouid.size(), 3u);
  EXPECT_DOUBLE_EQ(r.curve_ouid[0], (1.0 + 0.5) / 2);  // both tracks have length >= 1
  EXPECT_DOUBLE_EQ(r.curve_ouid[1], 0.75);               // only the first: (1 + 0.5) / 2
  EXPECT_DOUBLE_EQ(r.curve_ouid[2], 0.5);                // (1 + 0.5 + 0) / 3
}

// Interval and kernel variance values below were computed once with an independent plain-python
// implementation of the formula in docs/metrics.md (a throw-away script, double precision),
// and copied here.
TEST(EaoInterval, MatchesAnIndependentComputation) {
  EXPECT_EQ(EaoInterval({2, 4, 4, 5, 9, 10}), std::make_pair(2, 5));
  EXPECT_EQ(EaoInterval({3, 5, 10}), std::make_pair(3, 6));
  EXPECT_EQ(EaoInterval({6, 3, 2}), std::make_pair(2, 4));
  EXPECT_EQ(EaoInterval({10, 20, 30, 40, 100, 12, 13}), std::make_pair(7, 30));
  EXPECT_NEAR(LengthKernelVariance({2, 4, 4, 5, 9, 10}), 2.1840395351281128, 1e-12);
  EXPECT_NEAR(LengthKernelVariance({6, 3, 2}), 1.158914949772507, 1e-12);
  EXPECT_NEAR(LengthKernelVariance({10, 20, 30, 40, 100, 12, 13}), 192.23016790307483, 1e-9);
}

TEST(EaoInterval, DensityIsNormalisedOverOneToMaxLength) {
  const auto p = LengthDensity({6, 3, 2});
  ASSERT_EQ(p.size(), 6u);
  double s = 0;
  for (double v : p) s += v;
  EXPECT_NEAR(s, 1.0, 1e-15);
  // Independent values (python, as above): p(1..6).
  const double expected[] = {0.117832, 0.234997, 0.237785, 0.143177, 0.120761, 0.145447};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(p[i], expected[i], 5e-7) << "x = " << i + 1;
}

TEST(EaoInterval, PeakTieTakesTheFirstMaximumAndNeighbourTieGrowsHigh) {
  // {2, 4}: equal density at 2 and 4; the peak is 2; then 3 (0.233) beats 1 (0.117): [2, 3].
  EXPECT_EQ(EaoInterval({4, 2}), std::make_pair(2, 3));
}

TEST(EaoInterval, FewerThanTwoDistinctLengthsSpanTheWholeRange) {
  EXPECT_EQ(EaoInterval({7, 7, 7}), std::make_pair(1, 7));
  EXPECT_EQ(EaoInterval({5}), std::make_pair(1, 5));
  EXPECT_EQ(EaoInterval({}), std::make_pair(0, 0));
  EXPECT_THROW(LengthDensity({3, 3}), std::invalid_argument);
}

// The worked example of docs/metrics.md ("EAO: a worked example"), numbers computed by hand there.
TEST(EaoWorkedExample, MatchesTheDocument) {
  // g1 (x=0) frames 1-6, g2 (x=100) frames 1-3, g3 (x=200) frames 5-6.
  std::vector<GroundTruthBox> gt;
  for (int f = 1; f <= 6; ++f) gt.push_back(Gt(f, 1, 0));
  for (int f = 1; f <= 3; ++f) gt.push_back(Gt(f, 2, 100));
  for (int f = 5; f <= 6; ++f) gt.push_back(Gt(f, 3, 200));
  // A = 1, B = 2, C = 3, D = 4.
  const std::vector<TrackBox> tr = {
      Tr(1, 1, 0, 1.0), Tr(2, 1, 0, 0.8), Tr(3, 1, 0, 0.6), Tr(4, 2, 0, 0.9), Tr(5, 2, 0, 0.7),
      Tr(6, 1, 0, 0.5), Tr(1, 4, 100, 1.0), Tr(2, 4, 100, 0.8), Tr(3, 4, 100, 0.4),
      Tr(5, 1, 200, 1.0), Tr(6, 3, 200, 0.8)};
  const auto m = Evaluate(gt, tr);
  ASSERT_EQ(m.eao_credits.size(), 3u);
  EXPECT_EQ(m.eao_credits[0].ouid, (std::vector<double>{1.0, 0.8, 0.6, 0.0, 0.0, 0.5}));
  EXPECT_EQ(m.eao_credits[0].auid, (std::vector<double>{1.0, 0.8, 0.6, 0.9, 0.7, 0.0}));
  EXPECT_EQ(m.eao_credits[1].ouid, (std::vector<double>{1.0, 0.8, 0.0}));
  EXPECT_EQ(m.eao_credits[1].auid, (std::vector<double>{1.0, 0.8, 0.0}));
  EXPECT_EQ(m.eao_credits[2].ouid, (std::vector<double>{1.0, 0.0}));
  EXPECT_EQ(m.eao_credits[2].auid, (std::vector<double>{0.0, 0.8}));
  EXPECT_EQ(m.eao.n_lo, 2);
  EXPECT_EQ(m.eao.n_hi, 4);
  const std::vector<double> phi_o = {1.0, 23.0 / 30, 0.7, 0.6, 0.48, 2.9 / 6};
  const std::vector<double> phi_a = {2.0 / 3, 2.2 / 3, 0.7, 0.825, 0.8, 4.0 / 6};
  ASSERT_EQ(m.eao.curve_ouid.size(), 6u);
  for (int n = 0; n < 6; ++n) {
    EXPECT_NEAR(m.eao.curve_ouid[n], phi_o[n], 1e-14) << "N = " << n + 1;
    EXPECT_NEAR(m.eao.curve_auid[n], phi_a[n], 1e-14) << "N = " << n + 1;
  }
  EXPECT_NEAR(m.eao.eao_ouid, 31.0 / 45, 1e-14);     // 0.68889
  EXPECT_NEAR(m.eao.eao_auid, 67.75 / 90, 1e-14);    // 0.75278
}

}  // namespace
}  // namespace skytrack::eval
