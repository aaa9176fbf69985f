#pragma once
// Distance calibration of a re-identification model: the distributions of embedding distance for
// same and different identities on validation chips, and a fitted map from distance to
// log-likelihood ratio, llr(d) = a + b d, by logistic regression with each class weighted to half
// the total (so the fitted logit is the log-likelihood ratio, free of the class prior). Newton's
// method on the weighted log-loss.
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace skytrack::learn {

struct DistanceCalibration {
  double a = 0, b = 0;         // llr(d) = a + b * d
  int same_pairs = 0, different_pairs = 0;
  double same_mean = 0, same_sd = 0, different_mean = 0, different_sd = 0;
  double bin_width = 0;        // histograms over [0, bins * bin_width)
  std::vector<int> same_histogram, different_histogram;
  double Llr(double distance) const { return a + b * distance; }
};

// Needs at least one pair of each kind (std::invalid_argument otherwise).
DistanceCalibration FitDistanceCalibration(const std::vector<double>& same,
                                           const std::vector<double>& different, int bins = 20);
nlohmann::json ToJson(const DistanceCalibration& c);

// Logistic regression of "same" against "other" with a fixed offset of weight 1 in the logit:
// P(same) = sigmoid(a + b x + offset), each class weighted to half the total (so a + b x +
// offset is a log-likelihood ratio, free of the class prior). For a score made of a learned
// similarity x, which needs a scale, plus a term that already is a calibrated log-density
// (DeepEKF's box head). Newton's method; needs one value of each class and offsets of the same
// length as their values (std::invalid_argument otherwise).
struct OffsetLogisticFit {
  double a = 0, b = 0;
};
OffsetLogisticFit FitLogisticWithOffset(const std::vector<double>& same_x,
                                        const std::vector<double>& same_offset,
                                        const std::vector<double>& other_x,
                                        const std::vector<double>& other_offset);

// P(score of a positive > score of a negative) over (score, 1 positive / 0 negative) pairs, ties
// counted half (the area under the ROC curve); 0 without one of each.
double PairAuc(std::vector<std::pair<double, int>> scored);

}  // namespace skytrack::learn
