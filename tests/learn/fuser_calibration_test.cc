// The adaptive fuser's fit (learn/fuser_calibration.h) on synthetic pairs whose visual score
// carries identity only for large boxes: the fit trusts the visual score more as boxes grow,
// and its fused score separates the pairs better than the fixed 50/50 one.
#include "learn/fuser_calibration.h"

#include <random>

#include <gtest/gtest.h>

namespace skytrack::learn {
namespace {

std::vector<FusionPair> Synthetic(uint64_t seed, int n) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> log_h(2.0, 7.0);  // 4 to 128 px
  std::vector<FusionPair> pairs;
  for (int i = 0; i < n; ++i) {
    FusionPair p;
    p.same = i % 2 == 0;
    p.conditions.box_height_px = std::exp2(log_h(rng));
    const double informative = p.conditions.box_height_px >= 32 ? 1.0 : 0.0;
    p.llr_kinematic = (p.same ? 1.0 : -1.0) + 1.5 * noise(rng);
    p.llr_visual = informative * (p.same ? 2.0 : -2.0) + 1.5 * noise(rng);
    pairs.push_back(p);
  }
  return pairs;
}

TEST(FuserCalibration, TheFitTrustsTheVisualScoreWhereItCarriesIdentity) {
  const std::vector<FusionPair> fit = Synthetic(1, 6000), test = Synthetic(2, 4000);
  double intercept = 0;
  const tracker::AdaptiveFusionWeights w = FitFusionWeights(fit, &intercept);
  EXPECT_GT(w.visual()[1], 0.1) << "visual weight grows with the box height";
  double k_small = 0, v_small = 0, k_large = 0, v_large = 0;
  w.Weights({8, 0, 0}, &k_small, &v_small);
  w.Weights({96, 0, 0}, &k_large, &v_large);
  EXPECT_LT(v_small / (k_small + v_small), v_large / (k_large + v_large));
  const FusionFigures f = FusionFiguresOf(test, w);
  EXPECT_EQ(f.same, 2000);
  EXPECT_EQ(f.other, 2000);
  EXPECT_GT(f.auc_adaptive, f.auc_fixed + 0.01) << f.auc_adaptive << " vs " << f.auc_fixed;
  // The same pairs give the same weights.
  double again = 0;
  const tracker::AdaptiveFusionWeights w2 = FitFusionWeights(fit, &again);
  EXPECT_EQ(w2.visual(), w.visual());
  EXPECT_THROW(FitFusionWeights({fit[0]}, &again), std::invalid_argument);
}

}  // namespace
}  // namespace skytrack::learn
