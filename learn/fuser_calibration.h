#pragma once
// The adaptive fuser's weights (tracker/adaptive_fuser.h; docs/trackers.md "Adaptive fusion"),
// fitted on a tracklet dataset (`skytrack dataset tracklets --images`, randomized scenes, never
// the test scenes). For one configuration's kinematic and visual parts (their default options,
// the shipped models), every entity of every sequence is followed as a correctly associated
// track would be: initiated at its first detection, predicted each frame, updated with its own
// detection, missed where it has none and, with probability drop_probability (the run's seeded
// generator), where it has one, so that frames since the last detection span 0 to max_misses
// (the walk ends after more and starts again at the next detection). Each frame, the entity's
// hypothesis is compared with its own detection ("same") and with up to max_others of the
// frame's other detections, drawn at random ("other"); the pairs inside the kinematic gate
// (the ones a fuser weighs) keep both scores and the conditions of the pair. A logistic
// regression, the two classes weighted equally and a small ridge, fits
//   logit P(same) = a + sum_j k_j phi_j llr_kinematic + sum_j v_j phi_j llr_visual
// on the train and validation sequences; figures on the test split: the pairs' AUC of the
// fused score with the fitted weights against the fixed 50/50 ones, and the mean visual weight
// per box-height band and per frames-since-update band.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "tracker/adaptive_fuser.h"

namespace skytrack::learn {

struct FuserCalibrationOptions {
  std::string data_dir;        // the tracklet dataset (with images)
  std::string models_dir;      // "": the default models directory
  std::string configuration = "mht-geoekf-ssd";  // whose kinematic and visual parts
  uint64_t seed = 1;
  double drop_probability = 0.15;
  int max_misses = 10;
  int max_others = 6;
  bool progress = false;
};

// One pair inside the kinematic gate.
struct FusionPair {
  bool same = false;
  double llr_kinematic = 0, llr_visual = 0;
  tracker::FusionConditions conditions;
};

struct FusionFigures {
  long same = 0, other = 0;
  double auc_fixed = 0, auc_adaptive = 0;  // P(score of a same pair > an other pair's), ties half
  // Mean visual share w_v / (w_k + w_v) of the pairs per band (the band's lower edge in the key).
  std::vector<std::pair<double, double>> visual_weight_by_height_px, visual_weight_by_misses;
};

struct FuserCalibrationResult {
  tracker::AdaptiveFusionWeights weights;
  double intercept = 0;
  FusionFigures fit, held_out;
  long sequences_fit = 0, sequences_held_out = 0;
};

// The logistic fit above (Newton's method with step halving; classes weighted to half each; ridge
// 1e-6 per pair). std::invalid_argument without a pair of each class.
tracker::AdaptiveFusionWeights FitFusionWeights(const std::vector<FusionPair>& pairs,
                                                double* intercept);
FusionFigures FusionFiguresOf(const std::vector<FusionPair>& pairs,
                              const tracker::AdaptiveFusionWeights& weights);

// InputError on a dataset without images, not a tracklet dataset, or an unknown configuration or
// one without a visual part.
FuserCalibrationResult CalibrateFuser(const FuserCalibrationOptions& options);
// The weights file (tracker/adaptive_fuser.h ReadAdaptiveFusionWeights) with the options, the
// figures and `card` (commands, dataset, times) beside the weights.
nlohmann::json FuserCalibrationJson(const FuserCalibrationOptions& options,
                                    const FuserCalibrationResult& result, const nlohmann::json& card);

}  // namespace skytrack::learn
