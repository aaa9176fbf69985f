// The chi-square gates (tracker/chi_square.h): the quantiles invert the CDFs and give the
// standard tables' values; probabilities outside (0, 1) are refused.
#include "tracker/chi_square.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

namespace skytrack::tracker {
namespace {

TEST(ChiSquare, TheQuantilesInvertTheCdfsAndMatchTheTables) {
  EXPECT_NEAR(Chi2Dof4Quantile(0.99), 13.2767, 5e-5);  // Abramowitz and Stegun, Table 26.8
  EXPECT_NEAR(Chi2Dof4Quantile(0.999), 18.4668, 5e-5);
  EXPECT_NEAR(Chi2Dof2Quantile(0.99), 9.2103, 5e-5);
  for (double p : {0.01, 0.5, 0.8, 0.9, 0.99, 0.999999}) {
    EXPECT_NEAR(Chi2Dof4Cdf(Chi2Dof4Quantile(p)), p, 1e-12) << p;
    EXPECT_NEAR(1 - std::exp(-Chi2Dof2Quantile(p) / 2), p, 1e-12) << p;
  }
  EXPECT_LT(Chi2Dof4Quantile(0.8), Chi2Dof4Quantile(0.9));
}

TEST(ChiSquare, AProbabilityOutsideTheOpenUnitIntervalIsRefused) {
  for (double p : {0.0, 1.0, -0.5, 2.0, std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_THROW(Chi2Dof4Quantile(p), std::invalid_argument) << p;
    EXPECT_THROW(Chi2Dof2Quantile(p), std::invalid_argument) << p;
  }
}

}  // namespace
}  // namespace skytrack::tracker
