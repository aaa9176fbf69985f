#include "sim/pipeline/random.h"

#include <algorithm>
#include <cmath>

namespace skytrack::sim::pipeline {

double Uniform01(Rng& rng) { return double(rng() >> 11) * (1.0 / 9007199254740992.0); }

double StandardNormal(Rng& rng) {
  const double u1 = 1.0 - Uniform01(rng);  // (0, 1]
  const double u2 = Uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

int Poisson(Rng& rng, double lambda) {
  if (!(lambda > 0)) return 0;
  if (lambda > 30) return std::max(0, int(std::lround(lambda + std::sqrt(lambda) * StandardNormal(rng))));
  const double limit = std::exp(-lambda);
  int k = 0;
  double p = Uniform01(rng);
  while (p > limit) {
    ++k;
    p *= Uniform01(rng);
  }
  return k;
}

}  // namespace skytrack::sim::pipeline
