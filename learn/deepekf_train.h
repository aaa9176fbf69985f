#pragma once
// Training of DeepEKF (`skytrack train deepekf`), torch-free interface; libtorch is inside
// learn/deepekf_train.cc only.
//
// Data: the training split of a tracklet dataset (learn/tracklets.h), prepared with the chip
// embedding of `reid_model` (learn/deepekf_data.h). Each step draws `batch` samples
// (learn::DrawSamples: input 1-16 frames, horizon 1-15 frames) from one seeded stream.
// Loss per sample:
//   association  -log softmax over the target frame's candidates of their latent
//                log-likelihoods LL_k = log N(mu_k - mu_track; 0, S_track + S_k), at the true one
//                (the true detection must be the most likely among the frame's other detections
//                and clutter)
//   calibration  box_weight * the Gaussian negative log-likelihood of the truth box (against the
//                anchor) under the box head's mean and variance (keeps the covariance calibrated)
// Adam, gradient norm clipped at 5, learning rate x0.1 for the last 30 % of the epochs.
// After each epoch: the validation split's association accuracy and mean loss; MODEL.pt is
// rewritten. At the end: the likelihood calibration llr = a + b latent + box (the latent
// log-likelihood scaled, the box head's log-density of the candidate's centre with weight 1;
// logistic regression with that offset, classes weighted to half each, true vs other candidates
// of the validation samples; learn/calibration.h).
// Determinism: torch::manual_seed(seed), the sampler's seed derived from seed, explicit threads.
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "learn/deepekf_data.h"
#include "tracker/learned/deepekf_model.h"

namespace skytrack::learn {

struct DeepEkfTrainOptions {
  std::string data_dir;         // tracklet dataset
  std::string out_path;         // MODEL.pt
  std::string reid_model;       // the Siamese backbone for the chip embeddings (MODEL.pt)
  int epochs = 12;              // [1, 10000]
  int steps_per_epoch = 250;    // [1, 1000000]
  int batch = 32;               // samples per step, [1, 4096]
  int max_steps = 0;            // > 0: stop after this many steps in all (tests)
  double learning_rate = 1e-3;
  double box_weight = 0.5;
  int max_candidates = 16;      // [2, 256]
  int validation_samples = 1500;
  uint64_t seed = 1;
  int threads = 1;              // [1, 256]
  tracker::learned::DeepEkfConfig config;
  bool IsValid(std::string* error) const;
};

struct DeepEkfTrainProgress {
  int epoch = 0, epochs = 0, step = 0, steps_per_epoch = 0;
  double loss = 0, elapsed_s = 0, remaining_s = 0;
  bool epoch_done = false;
  // Before training: the chips of the sequences are embedded (prepared k of n sequences).
  bool preparing = false;
  int prepared = 0, to_prepare = 0;
  double validation_accuracy = 0, validation_loss = 0;
};

struct DeepEkfTrainResult {
  std::vector<double> epoch_loss, epoch_association_loss, epoch_box_loss;
  std::vector<double> validation_accuracy, validation_loss;
  std::vector<double> first_steps_loss;  // the first 10 steps (does the loss fall?)
  int steps = 0, parameters = 0;
  int train_sequences = 0, validation_sequences = 0;
  double prepare_seconds = 0, train_seconds = 0;
  // calibration: llr = llr_a + llr_b * latent log-likelihood + llr_box_weight * box centre
  // log-density (tracker/learned/deepekf.h DeepEkfLlrMap)
  double llr_a = 0, llr_b = 1, llr_box_weight = 1;
  int calibration_true = 0, calibration_other = 0;
  // The density of the calibration's other candidates around the anchor, as the mean over the
  // validation samples of log(others / area), the area in squared anchor box heights: the disc
  // out to the farthest candidate when the frame had more detections than max_candidates, else
  // the whole image. The comparator's clutter null (DeepEkfOptions::clutter_null) reads it.
  // NaN when no sample had another candidate.
  double negatives_log_density = std::numeric_limits<double>::quiet_NaN();
  // The horizon level (DeepEkfOptions::horizon_level): the true candidates' latent
  // log-likelihood against ln h by least squares, latent ~ c0 + c1 ln h (h the sample's horizon
  // in frames), and the same fit as llr_a, llr_b on the latent minus that level:
  // llr = level_a + level_b (latent - c0 - c1 ln h) + llr_box_weight box. A degenerate fit (no
  // data, b <= 0) gives c0 = c1 = a = 0, b = 1e-3 (the latent term nearly neutral, as llr_b).
  double level_c0 = std::numeric_limits<double>::quiet_NaN(), level_c1 = 0, level_a = 0,
         level_b = 1;
  std::string blas;
};

// Trains and writes options.out_path (after every epoch). Throws InputError for bad options or
// data.
DeepEkfTrainResult TrainDeepEkf(const DeepEkfTrainOptions& options,
                                const std::function<void(const DeepEkfTrainProgress&)>& progress = {});

// Only the likelihood calibration of the trained model options.out_path (unchanged), on the
// validation samples training drew (the same data, seed, max_candidates, validation_samples and
// reid_model); fills the calibration fields, validation_sequences, parameters, prepare_seconds
// and blas of the result.
DeepEkfTrainResult RecalibrateDeepEkf(const DeepEkfTrainOptions& options);

// DeepEkfTrainResult::negatives_log_density of `samples` (built with `max_candidates`): per sample
// with another candidate, log(others / area), the area in squared anchor box heights (the disc
// out to the farthest candidate from the anchor's centre when the sample holds max_candidates,
// else the anchor's image); their mean, NaN when there is none.
double NegativesLogDensity(const std::vector<DeepEkfSample>& samples, int max_candidates);

// Least squares of `latent` on ln(max(1, horizon)): {c0, c1} with latent ~ c0 + c1 ln h; {NaN, 0}
// when the sizes differ or there is no point, c1 = 0 when every horizon is the same.
std::pair<double, double> LatentHorizonLevel(const std::vector<int>& horizons,
                                             const std::vector<double>& latents);

}  // namespace skytrack::learn
