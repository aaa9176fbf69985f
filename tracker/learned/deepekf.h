#pragma once
// DeepEKF comparator `deepekf` (paper sections "Short-Term Tracking" and "Long-Term Tracking"):
// a recurrent encoder-decoder that models the aircraft's motion, the sensor's pointing, the zoom
// and the target's motion together, sees the target through the Siamese chip embedding and its
// surroundings through an attention over the context crop's feature map, and scores a detection
// by the likelihood of its own encoding under the tracklet's projection in latent space
// (tracker/learned/README.md "DeepEKF"; the network: deepekf_net.h; the features:
// deepekf_features.h). Torch-free: inference is behind DeepEkfModel and ChipEmbedder.
//
// Per hypothesis (DeepEkfState): a ring buffer of its last max_steps detected steps (the newest
// is the anchor), the decoder features of every frame since the anchor, its cached encoding and
// this frame's projection. Per frame:
//   BeginFrame     the frame's camera view; every detection's chip embedded (Siamese backbone)
//                  and its context crop's feature map, in one batch each
//   PredictBatch   appends the frame to every hypothesis's horizon (misses advance dt), encodes
//                  the hypotheses whose steps changed (one batch) and projects all of them dt
//                  frames ahead (one batch)
//   CompareBatch   the gate: the detection's centre against the box head's predicted centre,
//                  d^2 = sum over x, y of (t - mu)^2 / (var + gate_floor^2) <= gate_chi2 (box
//                  heights of the anchor); the pairs in the gate go through the candidate
//                  encoder in one batch; log-likelihood LL = log N(mu_det - mu_track; 0,
//                  S_track + S_det), and the score's llr is the card's calibration
//                  clamp(a + b LL, +-max_abs_llr) (log_likelihood = llr, null 0); the box
//                  term's centre variance at most (k sd_prior)^2 + (mu_head - mu_prior)^2,
//                  k = max_box_sd_over_prior (counted in deepekf_box_sd_capped when it binds)
// A hypothesis further than the model's max_horizon frames from its anchor is not projected: its
// pairs are out of the gate (counted in deepekf_beyond_horizon). Frames without metadata give
// zero ego-motion features (counted in deepekf_no_metadata_frames); a detection without a chip
// has a zero embedding and context (deepekf_no_chip). Non-finite features or scores are set to
// 0 / out of gate and counted (health().non_finite).
#include <cmath>
#include <deque>
#include <map>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tracker/comparator.h"
#include "tracker/learned/deepekf_model.h"
#include "tracker/learned/embedder.h"
#include "tracker/options.h"

namespace skytrack::tracker::learned {

struct DeepEkfOptions {
  std::string model = "deepekf.pt";        // its card MODEL.json beside it (calibration)
  // The chip embedding the model was trained with (its card's reid_model): deepekf-reid.pt is
  // a small attention re-identification model (32 px input, 16 base channels) trained for it.
  std::string reid_model = "deepekf-reid.pt";
  double gate_chi2 = 5.99;                  // 2 dof, p = 0.95 (13.82, p = 0.999, before 2026-12-25:
                                            // docs/experiments.md, "A smaller embedder for DeepEKF")
  double gate_floor = 0.25;                 // box heights added (squared) to the gate's variance
  double max_abs_llr = 15;
  // A hypothesis of at most this many detections is scored by its geo EKF prior instead of the
  // network: the geo EKF's likelihood of the detection's foot point and size against its null
  // (a detection uniform over the image) and its gate (4 dof, p = 0.99), the numbers of
  // mht-geoekf-ssd's geo EKF over the same detections. 0: the network from the first detection.
  int prior_steps = 0;
  // Where the frame's geo EKF prior is known, the box term's centre variance per axis is at most
  // (k sd_prior)^2 + (mu_head - mu_prior)^2 (the prior's mean and sd: decoder features 8-9 and
  // 13-14): the network may widen the geo EKF's spread only as far as it moves the geo EKF's
  // mean. The head widened it about 2.5 times on established tracks while keeping its mean, so
  // that a look-alike 1.7 box heights away still scored llr +3 to +4; held at the prior's alone
  // (without the mean term) a fast car through a zoom, whose mean the network rightly moves,
  // broke into two tracks (docs/experiments.md, "DeepEKF: the box spread held at the geo EKF
  // prior's"). The gate keeps the head's own spread. 0: the head's spread as it is.
  double max_box_sd_over_prior = 1;
  // The score's null. The calibrated llr is the odds of the true detection against the other
  // detections nearest the track in the training frames (the card's calibration); the MHT's other
  // comparators score against a detection uniform over the image (clutter), the null the MHT's
  // track score assumes. true: llr + log(A / h0^2) + rho, with A the image's area (px^2), h0 the
  // anchor's box height (px) and rho the card's negatives_log_density (the training's other
  // candidates per squared box height, as a log): the density of what the network was trained to
  // reject replaced by the clutter's. A few-pixel target in a wide image then scores as far
  // above the null as the geo EKF scores it. The card must have negatives_log_density.
  bool clutter_null = true;
  // The box written out on a missed frame (OutputBox) is the geo EKF prior's box for the frame
  // where the prior is known, not the box head's mean. Over the own and edge scenes the head's
  // mean placed the boxes of a target between its detections worse than the prior did; as the
  // PredictedBox the MHT's P_D and the closed loop's camera read, the head's mean kept the
  // camera on its target better (docs/experiments.md, "DeepEKF against the clutter null, with
  // the prior's boxes"), so PredictedBox stays the head's. false: the head's mean for both.
  bool prior_box = true;
  // The latent term against its level at the hypothesis's horizon. The latent log-likelihood of
  // the true detection falls with the frames since the anchor (the validation split's true
  // candidates: -5.9 at 1 frame, -22.5 at 11-15 frames, about c0 + c1 ln h with c0 = -5.94,
  // c1 = -6.44), so one calibration over every horizon scores a coasting hypothesis below a
  // freshly updated one for any detection: in the MHT, where hypotheses of different horizons
  // compete for a detection, a look-alike a box height from a just-updated track took it from
  // the track that had coasted to it (two_runners_road after the oak). true: llr = a_h + b_h
  // (latent - c0 - c1 ln h) + box_weight box with the card's calibration.llr.horizon_level
  // (fitted on the same validation samples); false: a + b latent + box_weight box. Measured,
  // not adopted (docs/experiments.md, 2026-12-25, "The latent term against its horizon level"):
  // at 1280 x 720 it lifted two_runners_road (the best DeepEKF row's EAO(oUID) 0.501 -> 0.568)
  // and was level on the edge suite and the own scenes, but at the baselines' 640 x 360 both
  // shipped scenarios fell a little for every DeepEKF row.
  bool horizon_level = false;
  int threads = 1;

  // Whether every option keeps its rule in DeepEkfOptionTable(); otherwise false and *error
  // (when not null) is "KEY: VALUE: RULE", the text --set gives. The comparator calls it.
  bool IsValid(std::string* error) const;
};

// The options of the "deepekf" part: what --set, a tracker file and IsValid check.
const OptionTable<DeepEkfOptions>& DeepEkfOptionTable();

// The calibrated log-likelihood ratio of a detection from a DeepEKF card ("calibration"."llr"):
// llr = a + b * latent + box_weight * box, with latent the latent-space log-likelihood and box
// the box head's log-density of the detection's centre (DeepEkfLogLikelihood is their sum). A
// card without "box_weight" (written before it) has llr = a + b (latent + box): box_weight = b.
// InputError naming the file unless a, b and box_weight are finite, b > 0 and box_weight >= 0.
// The card's "negatives_log_density" (optional; NaN when absent) is what clutter_null reads.
// The card's "horizon_level" (optional; NaN when absent) is what horizon_level reads: {c0, c1,
// a, b}, the true candidates' latent level c0 + c1 ln h (h the frames since the anchor, at least
// 1) and the calibration of the latent against it; InputError unless all four are finite and
// b > 0.
struct DeepEkfLlrMap {
  double a = 0, b = 1, box_weight = 1;
  double negatives_log_density = std::numeric_limits<double>::quiet_NaN();
  double level_c0 = std::numeric_limits<double>::quiet_NaN(), level_c1 = 0, level_a = 0,
         level_b = 1;
  bool has_horizon_level() const { return std::isfinite(level_c0); }
  double Llr(double latent, double box) const { return a + b * latent + box_weight * box; }
  // With the horizon level: h = max(1, horizon_frames).
  double LevelLlr(double latent, double box, int horizon_frames) const {
    const double h = horizon_frames < 1 ? 1.0 : double(horizon_frames);
    return level_a + level_b * (latent - level_c0 - level_c1 * std::log(h)) + box_weight * box;
  }
};
DeepEkfLlrMap ReadDeepEkfLlrMap(const std::string& card_path);

class DeepEkfState final : public SignatureState {
 public:
  std::unique_ptr<SignatureState> Clone() const override {
    return std::make_unique<DeepEkfState>(*this);
  }
  std::deque<std::shared_ptr<const DeepEkfStep>> steps;  // oldest first; back() is the anchor
  GeoPrior prior;                                         // the geo EKF over `steps`
  std::vector<DecoderFeatureVector> horizon;             // frames after the anchor so far
  // The prior box's excess over the feature clamp in the horizon's last frame (PriorBox::excess;
  // zeros almost always): PredictedBox and OutputBox add it to the clamped boxes.
  std::array<float, 4> prior_excess{};
  DeepEkfFrameView last_view;                            // of the last frame predicted (no camera)
  int frame = 0;                                         // last frame predicted or updated
  std::shared_ptr<const TrackletEncoding> encoding;      // of `steps` (null: not yet)
  std::optional<LatentGaussian> projection;              // for `frame` (null: none)
  // The decoder after the horizon's frames projected so far (null: none): a miss's next frame
  // decodes one step from it.
  std::shared_ptr<const DecoderCarry> carry;
  // The geo EKF prior's prediction for `frame` (when prior_scored: DeepEkfOptions::prior_steps).
  bool prior_scored = false;
  Eigen::Vector4d prior_z = Eigen::Vector4d::Zero();
  FactoredCovariance<4> prior_S;
  const DeepEkfStep& anchor() const { return *steps.back(); }
};

class DeepEkfComparator final : public SignatureComparator {
 public:
  // Loads both models and the card (InputError naming the file).
  explicit DeepEkfComparator(DeepEkfOptions options);
  // For tests: loaded models and a calibration.
  DeepEkfComparator(DeepEkfOptions options, std::shared_ptr<const DeepEkfModel> model,
                    std::shared_ptr<const ChipEmbedder> embedder, DeepEkfLlrMap llr);

  std::string name() const override { return "deepekf"; }
  std::unique_ptr<SignatureState> Initiate(const Observation& obs,
                                           const FrameContext& frame) const override;
  void Predict(SignatureState& state, const FrameContext& frame) const override;
  void PredictBatch(const std::vector<SignatureState*>& states,
                    const FrameContext& frame) const override;
  Score Compare(const SignatureState& state, const Observation& obs,
                const FrameContext& frame) const override;
  void CompareBatch(const std::vector<const SignatureState*>& states,
                    const std::vector<Observation>& observations,
                    const std::vector<ComparePair>& pairs, const FrameContext& frame,
                    std::vector<Score>* scores) const override;
  std::unique_ptr<SignatureState> Update(const SignatureState& predicted, const Observation& obs,
                                         const FrameContext& frame) const override;
  bool PredictedBox(const SignatureState& state, BoundingBox* box) const override;
  bool OutputBox(const SignatureState& state, BoundingBox* box) const override;
  bool GateRegion(const SignatureState& predicted, const FrameContext& frame,
                  BoundingBox* region) const override;
  void BeginFrame(const FrameInput& frame) override;
  NumericalHealth health() const override;
  std::map<std::string, double> Counters() const override;

  const DeepEkfOptions& options() const { return options_; }
  // llr_ plus the clutter null's term when options().clutter_null, clamped to max_abs_llr.
  double Llr(double latent, double box, const DeepEkfStep& anchor, int horizon_frames,
             const FrameContext& frame) const;

 private:
  struct Features {  // what a detection brings
    std::shared_ptr<const std::vector<float>> embedding, context;
  };
  const DeepEkfFrameView& ViewFor(const FrameContext& frame) const;
  Features FeaturesOf(const Observation& obs, const FrameContext& frame) const;
  std::shared_ptr<const DeepEkfStep> StepOf(const Observation& obs, const FrameContext& frame) const;
  // The gate test of a detection against a projected state; fills the candidate input.
  bool InGate(const DeepEkfState& s, const Observation& obs, const FrameContext& frame,
              CandidateInput* input, Features* keep) const;
  // The box head's log-density of `target` under s.projection, its centre spread held to
  // (k sd_prior)^2 + (mu_head - mu_prior)^2 of s's frame, k = options_.max_box_sd_over_prior.
  double BoxLogLikelihood(const DeepEkfState& s, const std::array<float, 4>& target) const;

  DeepEkfOptions options_;
  std::shared_ptr<const DeepEkfModel> model_;
  std::shared_ptr<const ChipEmbedder> embedder_;
  DeepEkfLlrMap llr_;
  mutable DeepEkfViewBuilder views_;
  mutable DeepEkfFrameView view_;
  mutable int view_frame_ = -1;
  bool frame_begun_ = false;
  int frame_number_ = 0;
  std::vector<const unsigned char*> frame_chips_;
  std::vector<Features> frame_features_;
  mutable FeatureTrouble trouble_;
  mutable long encoded_ = 0, projected_ = 0, compared_ = 0, no_metadata_frames_ = 0,
               beyond_horizon_ = 0, no_chip_ = 0, outside_frame_ = 0, non_finite_scores_ = 0,
               prior_compared_ = 0, box_sd_capped_ = 0;
};

// Registers the part `deepekf` and the configurations mht-deepekf-ssd, mht-deepekf-siamese and
// mht-deepekf-siamese-attn (MHT, DeepEKF gates, fuser 0.5 / 0.5). Idempotent. Called by
// RegisterLearnedParts (learned_parts.h).
void RegisterDeepEkfParts();

}  // namespace skytrack::tracker::learned
