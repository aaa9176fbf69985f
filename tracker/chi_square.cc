#include "tracker/chi_square.h"

#include <cmath>
#include <stdexcept>

namespace skytrack::tracker {

double Chi2Dof4Cdf(double q) { return 1 - std::exp(-q / 2) * (1 + q / 2); }

double Chi2Dof4Quantile(double p) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("Chi2Dof4Quantile: p must be in (0, 1)");
  // The CDF is increasing in q: bisection to double precision.
  double lo = 0, hi = 1;
  while (Chi2Dof4Cdf(hi) < p) hi *= 2;
  for (int i = 0; i < 200 && lo < hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (Chi2Dof4Cdf(mid) < p ? lo : hi) = mid;
  }
  return hi;
}

double Chi2Dof2Quantile(double p) {
  if (!(p > 0 && p < 1)) throw std::invalid_argument("Chi2Dof2Quantile: p must be in (0, 1)");
  return -2.0 * std::log1p(-p);
}

}  // namespace skytrack::tracker
