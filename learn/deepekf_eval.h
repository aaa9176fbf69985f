#pragma once
// `skytrack eval-deepekf`: DeepEKF against the pixel EKF and the geo EKF on the held-out (test)
// sequences of a tracklet dataset, torch-free (DeepEkfModel, tracker comparators).
//
// Samples: learn::DrawSamples over the test split (input 1-16 frames, horizon 1-15 frames,
// `samples` of them, seed `seed`). Each model gets the same information per sample: the entity's
// detections in the input window, with their classes as the tracker gives them (the EKFs:
// Initiate on the first, then Predict and Update or Miss frame by frame through the window; the
// geo EKF's initial speed prior is by class; DeepEKF: its encoder over the same steps), then every
// frame up to the target frame is a miss (the EKFs Predict and Miss; DeepEKF's decoder runs the
// horizon). On the target frame every detection (at most max_candidates, the true one and the
// nearest others, as in training) is scored:
//   association_accuracy  share of samples whose true detection has the highest log-likelihood
//                         (EKF: Score::log_likelihood, out of its gate = -inf; DeepEKF: the
//                         latent log-likelihood)
//   mean_log_likelihood   mean log-likelihood of the true detection (each model's own units:
//                         pixels for the EKFs, the latent space for DeepEKF; out of gate counted
//                         at its value)
//   centre_error_hH       mean |predicted box centre - truth centre| / truth box height over the
//                         samples of horizon exactly H (1, 5, 10); the EKFs' PredictedBox, DeepEKF's
//                         box head plus the prior's excess over the feature clamp (the box
//                         DeepEkfComparator::PredictedBox gives)
// Conditions (a sample may be in several; from the sequence's events.csv, an event counts when it
// overlaps [last input frame, target frame]): zoom_change (zoom), platform_turn, gimbal_slew, gap
// (horizon >= 5 frames), steady (none of these).
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "learn/tracklets.h"

namespace skytrack::learn {

struct DeepEkfEvalOptions {
  std::string model;          // DeepEKF MODEL.pt
  std::string reid_model;     // the Siamese backbone it was trained with
  std::string data_dir;
  int samples = 3000;
  uint64_t seed = 4242;
  int max_candidates = 16;
  int threads = 1;
  std::string split = "test"; // "test" or "validation"
};

struct ModelFigures {
  long samples = 0;
  double association_accuracy = 0, mean_log_likelihood = 0;
  double centre_error_h1 = 0, centre_error_h5 = 0, centre_error_h10 = 0;
  long samples_h1 = 0, samples_h5 = 0, samples_h10 = 0;
};

struct DeepEkfEvalResult {
  // [model] with model in deepekf, pixel-ekf, geo-ekf.
  std::map<std::string, ModelFigures> overall;
  // [condition][model]
  std::map<std::string, std::map<std::string, ModelFigures>> conditions;
  double seconds = 0;
  long candidates = 0;
};

// The small fixed dataset on which `skytrack train deepekf` records the card's "check" figure and
// a test re-scores the shipped model: 6 sequences of 60 frames at 320x240, seed 4242 (its test
// split), 400 samples, seed 4242.
TrackletDatasetOptions DeepEkfCheckDatasetOptions(const std::string& out_dir, const std::string& assets_dir);
DeepEkfEvalOptions DeepEkfCheckEvalOptions(const std::string& model, const std::string& reid_model,
                                           const std::string& data_dir);

DeepEkfEvalResult EvaluateDeepEkf(const DeepEkfEvalOptions& options);
// {"overall": {MODEL: {...}}, "conditions": {CONDITION: {MODEL: {...}}}}
nlohmann::json ToJson(const DeepEkfEvalResult& r);
// A fixed-width table, one row per (condition, model).
std::string FormatTable(const DeepEkfEvalResult& r);

}  // namespace skytrack::learn
