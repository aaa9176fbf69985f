#pragma once
// Inference of a DeepEKF model (`skytrack train deepekf`), torch-free: libtorch stays inside
// tracker/learned/deepekf_net.cc. The network is documented in tracker/learned/README.md
// ("DeepEKF") and deepekf_net.h.
//
// Three batched calls per frame:
//   Encode(tracklets)            the LSTM encoder over each tracklet's steps -> its encoding
//   Project(encodings, horizons) the LSTM decoder run dt frames ahead, with attention over the
//                                encoder states and over the anchor's context feature map ->
//                                a latent Gaussian (mean, diagonal covariance) and the box head's
//                                predicted box (against the anchor) with its variance
//   EncodeCandidates(pairs)      a detection: one more encoder step from the tracklet's encoding,
//                                one decoder step (same weights) -> its latent Gaussian
// and LatentLogLikelihood: log N(mu_det - mu_track; 0, S_track + S_det).
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tracker/learned/deepekf_features.h"

namespace skytrack::tracker::learned {

struct DeepEkfConfig {
  int hidden = 64;            // LSTM width
  int latent = 8;             // n: the latent projection's dimension
  int embedding_dim = 128;    // chip embedding length (the Siamese backbone's)
  int embedding_proj = 32;    // the embedding's projection inside the encoder input
  int context_channels = 32;  // context feature map channels (8 x 8 tokens)
  int max_steps = 16;         // encoder steps kept per tracklet
  int max_horizon = 30;       // decoder frames at most (a prediction further ahead is not made)
};

// The context crop's feature map (kContextTokens x context_channels floats).
inline constexpr int kContextTokens = 64;

// A tracklet's encoding: the encoder's final state and its per-step outputs.
struct TrackletEncoding {
  int steps = 0;
  std::vector<float> h, c;        // hidden
  std::vector<float> outputs;     // steps x hidden
};

// A latent Gaussian; for a tracklet's projection also the predicted box against the anchor
// (BoxTarget's units) and its log variances.
struct LatentGaussian {
  std::vector<float> mean, log_var;  // latent
  std::array<float, 4> box_mean{}, box_log_var{};
};

struct TrackletInput {
  std::vector<StepFeatureVector> steps;                        // oldest first, <= max_steps
  std::vector<std::shared_ptr<const std::vector<float>>> embeddings;  // per step, null: zeros
};

// The decoder's state after the first `steps` frames of a tracklet's horizon (its h and c and
// the output fed to the next step): a projection one frame further then runs one decoder step
// instead of the whole horizon again (DeepEkfModel::Project).
struct DecoderCarry {
  int steps = 0;
  std::vector<float> h, c, out;  // hidden each
};

struct ProjectionInput {
  const TrackletEncoding* encoding = nullptr;
  const std::vector<float>* anchor_context = nullptr;     // null: zeros
  std::vector<DecoderFeatureVector> horizon;             // frames 1..dt, 1 <= dt <= max_horizon
  // Null, or the decoder after the first carry->steps (< dt) frames of this very horizon, the
  // encoding and the anchor context (a carry of Project on them).
  const DecoderCarry* carry = nullptr;
};

struct CandidateInput {
  const TrackletEncoding* encoding = nullptr;
  StepFeatureVector step{};                               // the detection against the anchor
  const std::vector<float>* embedding = nullptr;          // null: zeros
  const std::vector<float>* context = nullptr;            // null: zeros
  DecoderFeatureVector decoder{};                         // j = 0 features of its frame
};

// log N(a.mean - b.mean; 0, diag(exp(a.log_var) + exp(b.log_var))).
double LatentLogLikelihood(const LatentGaussian& a, const LatentGaussian& b);
// The box head's Gaussian log-density of a detection's centre, box_target[0..1] (BoxTarget: the
// centre against the anchor in anchor box heights), under the projection's box_mean / box_log_var.
double BoxCentreLogLikelihood(const LatentGaussian& projection,
                              const std::array<float, 4>& box_target);
// The same with each centre axis's log variance at most max_log_var[axis] (what the comparator's
// max_box_sd_over_prior uses; +infinity leaves the axis as the head gave it).
double BoxCentreLogLikelihood(const LatentGaussian& projection,
                              const std::array<float, 4>& box_target,
                              const std::array<double, 2>& max_log_var);
// A detection's log-likelihood under a tracklet's projection, what the comparator scores (through
// the card's calibration), the evaluation ranks and the trainer calibrates: the latent likelihood
// of the detection's own encoding (LatentLogLikelihood) plus the box head's log-density of its
// centre (BoxCentreLogLikelihood). The latent term carries appearance, context and motion; the
// box term is the kinematic check an EKF makes, and tells apart two look-alikes a box apart.
double DeepEkfLogLikelihood(const LatentGaussian& candidate, const LatentGaussian& projection,
                            const std::array<float, 4>& box_target);

class DeepEkfModel final {
 public:
  // Loads MODEL.pt (InputError naming the file when missing, corrupt or not a DeepEKF model);
  // `threads` >= 1 libtorch intra-op threads.
  static std::unique_ptr<DeepEkfModel> Load(const std::string& model_path, int threads = 1);
  // Writes an untrained model (weights drawn with torch::manual_seed(seed)) to MODEL.pt, for
  // tests and as the start of training.
  static void WriteUntrained(const std::string& model_path, const DeepEkfConfig& config,
                             uint64_t seed);
  ~DeepEkfModel();
  DeepEkfModel(const DeepEkfModel&) = delete;
  DeepEkfModel& operator=(const DeepEkfModel&) = delete;

  const DeepEkfConfig& config() const;
  int parameters() const;

  // Context feature maps of context crops (CutContextPixels, 64x64 CV_8UC3), one per crop; an
  // empty crop maps the mean grey. In chunks of 8 crops in channels-last memory (the first pass
  // of each batch size costs libtorch a new convolution primitive); ContextFeaturesAsTrained is
  // the same in one batch of training's memory layout, equal within float rounding (tested).
  std::vector<std::shared_ptr<const std::vector<float>>> ContextFeatures(
      const std::vector<cv::Mat>& crops) const;
  std::vector<std::shared_ptr<const std::vector<float>>> ContextFeaturesAsTrained(
      const std::vector<cv::Mat>& crops) const;
  // Every tracklet's encoding, in one batch without padding (rows of each length run only their
  // own steps); EncodeAsTrained is training's padded and masked batch, equal within float
  // rounding (tested).
  std::vector<std::shared_ptr<const TrackletEncoding>> Encode(
      const std::vector<TrackletInput>& tracklets) const;
  std::vector<std::shared_ptr<const TrackletEncoding>> EncodeAsTrained(
      const std::vector<TrackletInput>& tracklets) const;
  // The projections and the candidates' latents of a frame's rows. Rows that share a source
  // (an anchor's or a detection's context, a tracklet's encoding) read one copy of it by index
  // (DeepEkfNetImpl::DecodeShared / EncodeCandidateShared).
  // With `carries`, also each row's decoder after its whole horizon.
  std::vector<LatentGaussian> Project(
      const std::vector<ProjectionInput>& inputs,
      std::vector<std::shared_ptr<const DecoderCarry>>* carries = nullptr) const;
  std::vector<LatentGaussian> EncodeCandidates(const std::vector<CandidateInput>& inputs) const;
  // The same through the arithmetic of training (a gathered copy of every source per row,
  // torch's attention, every horizon decoded from its first frame: carries are ignored); equal
  // to the above within float rounding (tested), slower.
  std::vector<LatentGaussian> ProjectAsTrained(const std::vector<ProjectionInput>& inputs) const;
  std::vector<LatentGaussian> EncodeCandidatesAsTrained(const std::vector<CandidateInput>& inputs) const;

 private:
  struct Impl;
  explicit DeepEkfModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace skytrack::tracker::learned
