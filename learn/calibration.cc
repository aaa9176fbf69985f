#include "learn/calibration.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace skytrack::learn {
namespace {

void MeanSd(const std::vector<double>& v, double* mean, double* sd) {
  double s = 0, s2 = 0;
  for (double x : v) s += x;
  *mean = s / double(v.size());
  for (double x : v) s2 += (x - *mean) * (x - *mean);
  *sd = std::sqrt(s2 / double(v.size()));
}

}  // namespace

DistanceCalibration FitDistanceCalibration(const std::vector<double>& same,
                                           const std::vector<double>& different, int bins) {
  if (same.empty() || different.empty() || bins < 1)
    throw std::invalid_argument("FitDistanceCalibration: needs same and different pairs");
  DistanceCalibration c;
  c.same_pairs = static_cast<int>(same.size());
  c.different_pairs = static_cast<int>(different.size());
  MeanSd(same, &c.same_mean, &c.same_sd);
  MeanSd(different, &c.different_mean, &c.different_sd);
  // The weighted logistic regression without an offset.
  const OffsetLogisticFit fit = FitLogisticWithOffset(same, std::vector<double>(same.size(), 0.0),
                                                      different,
                                                      std::vector<double>(different.size(), 0.0));
  c.a = fit.a;
  c.b = fit.b;
  const double hi = std::max(*std::max_element(same.begin(), same.end()),
                             *std::max_element(different.begin(), different.end()));
  c.bin_width = hi > 0 ? hi * 1.0001 / bins : 1.0 / bins;
  c.same_histogram.assign(size_t(bins), 0);
  c.different_histogram.assign(size_t(bins), 0);
  auto bin = [&](double d) { return std::clamp(static_cast<int>(d / c.bin_width), 0, bins - 1); };
  for (double d : same) ++c.same_histogram[size_t(bin(d))];
  for (double d : different) ++c.different_histogram[size_t(bin(d))];
  return c;
}

OffsetLogisticFit FitLogisticWithOffset(const std::vector<double>& same_x,
                                        const std::vector<double>& same_offset,
                                        const std::vector<double>& other_x,
                                        const std::vector<double>& other_offset) {
  if (same_x.empty() || other_x.empty() || same_x.size() != same_offset.size() ||
      other_x.size() != other_offset.size())
    throw std::invalid_argument("FitLogisticWithOffset: needs values of each class, one offset each");
  // x is centred and scaled for conditioning.
  double mean = 0;
  for (double x : same_x) mean += x;
  for (double x : other_x) mean += x;
  mean /= double(same_x.size() + other_x.size());
  double var = 0;
  for (double x : same_x) var += (x - mean) * (x - mean);
  for (double x : other_x) var += (x - mean) * (x - mean);
  const double scale = std::max(1e-9, std::sqrt(var / double(same_x.size() + other_x.size())));
  const double ws = 0.5 / double(same_x.size()), wd = 0.5 / double(other_x.size());
  double a = 0, b = 0;  // in centred, scaled units
  for (int it = 0; it < 200; ++it) {
    double g0 = 0, g1 = 0, h00 = 0, h01 = 0, h11 = 0;
    auto add = [&](double x_raw, double off, double y, double w) {
      const double x = (x_raw - mean) / scale;
      const double z = std::clamp(a + b * x + off, -700.0, 700.0);
      const double p = 1 / (1 + std::exp(-z)), r = w * (p - y), q = w * p * (1 - p);
      g0 += r;
      g1 += r * x;
      h00 += q;
      h01 += q * x;
      h11 += q * x * x;
    };
    for (size_t i = 0; i < same_x.size(); ++i) add(same_x[i], same_offset[i], 1, ws);
    for (size_t i = 0; i < other_x.size(); ++i) add(other_x[i], other_offset[i], 0, wd);
    h00 += 1e-6;  // small ridge keeps separable data finite
    h11 += 1e-6;
    g0 += 1e-6 * a;
    g1 += 1e-6 * b;
    const double det = h00 * h11 - h01 * h01;
    if (!(det > 0)) break;
    const double da = (h11 * g0 - h01 * g1) / det, db = (h00 * g1 - h01 * g0) / det;
    a -= da;
    b -= db;
    if (std::abs(da) + std::abs(db) < 1e-12) break;
  }
  // a + b (x - mean) / scale = (a - b mean / scale) + (b / scale) x
  return {a - b * mean / scale, b / scale};
}

nlohmann::json ToJson(const DistanceCalibration& c) {
  return {{"llr", {{"form", "a + b * distance"}, {"a", c.a}, {"b", c.b}}},
          {"same", {{"pairs", c.same_pairs}, {"mean", c.same_mean}, {"sd", c.same_sd},
                    {"histogram", c.same_histogram}}},
          {"different", {{"pairs", c.different_pairs}, {"mean", c.different_mean},
                         {"sd", c.different_sd}, {"histogram", c.different_histogram}}},
          {"bin_width", c.bin_width}};
}

double PairAuc(std::vector<std::pair<double, int>> s) {
  std::sort(s.begin(), s.end());
  double npos = 0, nneg = 0, rank_sum = 0;
  for (size_t i = 0; i < s.size();) {
    size_t j = i;
    while (j < s.size() && s[j].first == s[i].first) ++j;
    const double mid = 0.5 * (double(i) + double(j - 1)) + 1.0;
    for (size_t k = i; k < j; ++k)
      if (s[k].second) rank_sum += mid, npos += 1;
      else nneg += 1;
    i = j;
  }
  if (npos == 0 || nneg == 0) return 0;
  return (rank_sum - npos * (npos + 1) / 2) / (npos * nneg);
}

}  // namespace skytrack::learn
