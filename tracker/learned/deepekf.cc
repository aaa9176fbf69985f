#include "tracker/learned/deepekf.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "tracker/configurations.h"
#include "tracker/geo_ekf.h"
#include "tracker/learned/siamese.h"
#include "tracker/parts.h"

namespace skytrack::tracker::learned {
namespace {

const OptionTable<DeepEkfOptions>& DeepEkfTable() {
  using T = DeepEkfOptions;
  static const auto t = OptionTable<T>()
      .File("model", &T::model, "the DeepEKF network (MODEL.pt; its card MODEL.json beside it "
                                "holds the likelihood calibration)")
      .File("reid_model", &T::reid_model, "the chip embedding network the model was trained with")
      .Real("gate_chi2", &T::gate_chi2, OptionRange::Above(0),
            "gate on the predicted box centre (chi-square, 2 dof)")
      .Real("gate_floor", &T::gate_floor, OptionRange::AtLeast(0),
            "box heights added to the gate's standard deviation (in quadrature)")
      .Real("max_abs_llr", &T::max_abs_llr, OptionRange::Above(0),
            "clamp of the calibrated log-likelihood ratio")
      .Int("prior_steps", &T::prior_steps, OptionRange::Closed(0, 1000),
           "hypotheses of at most this many detections are scored by their geo EKF prior (its "
           "likelihood against its null, its gate), not the network (0: never)")
      .Real("max_box_sd_over_prior", &T::max_box_sd_over_prior, OptionRange::AtLeast(0),
            "where the geo EKF prior is known, the box term's centre variance is at most (this "
            "times the prior's sd)^2 plus the square of the network's move of the prior's mean "
            "(the gate keeps the head's own; 0: the head's as it is)")
      .Bool("prior_box", &T::prior_box,
            "the box written out on a missed frame is the geo EKF prior's where it is known, not "
            "the box head's mean (which the MHT's P_D and the closed loop's camera read either way)")
      .Bool("clutter_null", &T::clutter_null,
            "score against a detection uniform over the image (the MHT's clutter null) instead of "
            "the training's nearest other detections: llr + log(image area / anchor box "
            "height^2) + the card's negatives_log_density")
      .Bool("horizon_level", &T::horizon_level,
            "the latent term against the true detection's level at the hypothesis's horizon "
            "(the card's calibration.llr.horizon_level), so that hypotheses coasting for "
            "different numbers of frames compete fairly for a detection (measured, not adopted)")
      .Int("threads", &T::threads, OptionRange::Closed(1, 64), "libtorch threads");
  return t;
}

// A comparator refuses options that break a rule of the part's table (the same text --set gives).
void CheckOptions(const DeepEkfOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("DeepEkfOptions: " + error);
}

DeepEkfFrameView WithoutCamera(const DeepEkfFrameView& v) {
  DeepEkfFrameView out = v;
  out.camera.reset();
  return out;
}

}  // namespace

const OptionTable<DeepEkfOptions>& DeepEkfOptionTable() { return DeepEkfTable(); }

bool DeepEkfOptions::IsValid(std::string* error) const { return DeepEkfOptionTable().Check(*this, error); }

DeepEkfLlrMap ReadDeepEkfLlrMap(const std::string& card_path) {
  const nlohmann::json llr =
      ReadCardLlrObject(card_path, "skytrack train deepekf", "latent log-likelihood + ...");
  const double a = llr["a"].get<double>(), b = llr["b"].get<double>();
  DeepEkfLlrMap m{a, b, b};
  if (!std::isfinite(m.a) || !std::isfinite(m.b) || !(m.b > 0))
    throw InputError(card_path, "calibration.llr: a must be finite and b finite and > 0 (a higher "
                                "likelihood must be more likely the same target)");
  if (llr.contains("box_weight")) {
    const nlohmann::json& w = llr["box_weight"];
    if (!w.is_number() || !std::isfinite(w.get<double>()) || !(w.get<double>() >= 0))
      throw InputError(card_path, "calibration.llr.box_weight: " + w.dump() +
                                      ": must be a finite number >= 0");
    m.box_weight = w.get<double>();
  }
  if (llr.contains("negatives_log_density")) {
    const nlohmann::json& d = llr["negatives_log_density"];
    if (!d.is_number() || !std::isfinite(d.get<double>()))
      throw InputError(card_path, "calibration.llr.negatives_log_density: " + d.dump() +
                                      ": must be a finite number");
    m.negatives_log_density = d.get<double>();
  }
  if (llr.contains("horizon_level")) {
    const nlohmann::json& h = llr["horizon_level"];
    const auto num = [&](const char* key, double* v) {
      if (!h.is_object() || !h.contains(key) || !h[key].is_number() ||
          !std::isfinite(h[key].get<double>()))
        throw InputError(card_path, std::string("calibration.llr.horizon_level.") + key + ": " +
                                        (h.is_object() && h.contains(key) ? h[key].dump() : "missing") +
                                        ": must be a finite number");
      *v = h[key].get<double>();
    };
    double c0 = 0, c1 = 0, a = 0, b = 0;
    num("c0", &c0);
    num("c1", &c1);
    num("a", &a);
    num("b", &b);
    if (!(b > 0))
      throw InputError(card_path, "calibration.llr.horizon_level.b: " + h["b"].dump() +
                                      ": must be > 0 (a higher likelihood must be more likely the "
                                      "same target)");
    m.level_c0 = c0;
    m.level_c1 = c1;
    m.level_a = a;
    m.level_b = b;
  }
  return m;
}

DeepEkfComparator::DeepEkfComparator(DeepEkfOptions options) : options_(std::move(options)) {
  CheckOptions(options_);
  if (options_.model.empty()) throw InputError("deepekf.model", "a model file is required");
  llr_ = ReadDeepEkfLlrMap(CardPathOf(options_.model));
  if (options_.clutter_null && !std::isfinite(llr_.negatives_log_density))
    throw InputError(CardPathOf(options_.model),
                     "calibration.llr.negatives_log_density: missing: deepekf.clutter_null needs it "
                     "(skytrack train deepekf ... --calibrate-only writes it)");
  if (options_.horizon_level && !llr_.has_horizon_level())
    throw InputError(CardPathOf(options_.model),
                     "calibration.llr.horizon_level: missing: deepekf.horizon_level needs it "
                     "(skytrack train deepekf ... --calibrate-only writes it)");
  model_ = DeepEkfModel::Load(options_.model, options_.threads);
  embedder_ = ChipEmbedder::Shared(options_.reid_model, options_.threads);
  if (embedder_->dim() != model_->config().embedding_dim)
    throw InputError(options_.reid_model, "its embedding has " + std::to_string(embedder_->dim()) +
                                              " values, the DeepEKF model " + options_.model +
                                              " reads " +
                                              std::to_string(model_->config().embedding_dim));
}

DeepEkfComparator::DeepEkfComparator(DeepEkfOptions options, std::shared_ptr<const DeepEkfModel> model,
                                     std::shared_ptr<const ChipEmbedder> embedder, DeepEkfLlrMap llr)
    : options_(std::move(options)), model_(std::move(model)), embedder_(std::move(embedder)), llr_(llr) {
  CheckOptions(options_);
  if (options_.clutter_null && !std::isfinite(llr_.negatives_log_density))
    throw std::invalid_argument("DeepEkfComparator: clutter_null without negatives_log_density");
  if (options_.horizon_level && !llr_.has_horizon_level())
    throw std::invalid_argument("DeepEkfComparator: horizon_level without the card's horizon_level");
  if (!model_ || !embedder_) throw std::invalid_argument("DeepEkfComparator: no model");
}

double DeepEkfComparator::BoxLogLikelihood(const DeepEkfState& s,
                                           const std::array<float, 4>& target) const {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  std::array<double, 2> max_log_var{kNone, kNone};
  const double k = options_.max_box_sd_over_prior;
  // The frame's decoder features hold the geo EKF prior's centre (x, y) and its log sds.
  if (k > 0 && !s.horizon.empty() && s.horizon.back()[kDecoderPriorKnown] > 0.5f) {
    const DecoderFeatureVector& prior = s.horizon.back();
    bool binds = false;
    for (size_t i = 0; i < 2; ++i) {
      const double sd = k * std::exp(double(prior[kDecoderPriorLogStd + i]));
      const double moved = double(s.projection->box_mean[i]) - double(prior[kDecoderPriorBox + i]);
      max_log_var[i] = std::log(sd * sd + moved * moved);
      binds = binds || double(s.projection->box_log_var[i]) > max_log_var[i];
    }
    if (binds) ++box_sd_capped_;
  }
  return BoxCentreLogLikelihood(*s.projection, target, max_log_var);
}

double DeepEkfComparator::Llr(double latent, double box, const DeepEkfStep& anchor,
                              int horizon_frames, const FrameContext& frame) const {
  double v = options_.horizon_level ? llr_.LevelLlr(latent, box, horizon_frames)
                                    : llr_.Llr(latent, box);
  if (options_.clutter_null) {
    const double h0 = std::max(1.0, anchor.box.h_px);
    const double area = std::max(1.0, double(frame.image_width_px) * double(frame.image_height_px));
    v += std::log(area / (h0 * h0)) + llr_.negatives_log_density;
  }
  if (!std::isfinite(v)) return -options_.max_abs_llr;
  return std::clamp(v, -options_.max_abs_llr, options_.max_abs_llr);
}

const DeepEkfFrameView& DeepEkfComparator::ViewFor(const FrameContext& frame) const {
  if (view_frame_ != frame.frame) {
    view_ = views_.View(frame.frame, frame.t_s, frame.image_width_px, frame.image_height_px,
                        frame.metadata);
    view_frame_ = frame.frame;
    if (!frame.metadata) ++no_metadata_frames_;
  }
  return view_;
}

void DeepEkfComparator::BeginFrame(const FrameInput& frame) {
  ViewFor(frame.context);
  frame_begun_ = true;
  frame_number_ = frame.context.frame;
  frame_chips_.assign(frame.observations.size(), nullptr);
  frame_features_.assign(frame.observations.size(), Features{});
  std::vector<cv::Mat> chips, contexts;
  std::vector<cv::Scalar> means;
  std::vector<size_t> at;
  for (size_t i = 0; i < frame.observations.size(); ++i) {
    const Observation& o = frame.observations[i];
    if (o.chip_pixels.empty()) continue;
    frame_chips_[i] = o.chip_pixels.data;
    chips.push_back(o.chip_pixels);
    means.push_back(o.frame_mean_bgr);
    contexts.push_back(o.context_pixels);
    at.push_back(i);
  }
  if (chips.empty()) return;
  const Embeddings e = embedder_->Embed(chips, means);
  const auto ctx = model_->ContextFeatures(contexts);
  for (size_t k = 0; k < at.size(); ++k) {
    frame_features_[at[k]].embedding = std::make_shared<const std::vector<float>>(
        e.row(static_cast<int>(k)), e.row(static_cast<int>(k)) + e.dim);
    frame_features_[at[k]].context = ctx[k];
  }
}

DeepEkfComparator::Features DeepEkfComparator::FeaturesOf(const Observation& obs,
                                                          const FrameContext& frame) const {
  if (obs.chip_pixels.empty()) {
    ++no_chip_;
    return {};
  }
  if (frame_begun_ && frame.frame == frame_number_ && obs.index >= 0 &&
      obs.index < static_cast<int>(frame_chips_.size()) &&
      frame_chips_[size_t(obs.index)] == obs.chip_pixels.data)
    return frame_features_[size_t(obs.index)];
  ++outside_frame_;
  Features f;
  const Embeddings e = embedder_->Embed({obs.chip_pixels}, {obs.frame_mean_bgr});
  f.embedding = std::make_shared<const std::vector<float>>(e.row(0), e.row(0) + e.dim);
  f.context = model_->ContextFeatures({obs.context_pixels}).at(0);
  return f;
}

std::shared_ptr<const DeepEkfStep> DeepEkfComparator::StepOf(const Observation& obs,
                                                             const FrameContext& frame) const {
  auto step = std::make_shared<DeepEkfStep>(MakeStep(obs.detection, ViewFor(frame)));
  const Features f = FeaturesOf(obs, frame);
  step->embedding = f.embedding;
  step->context = f.context;
  return step;
}

std::unique_ptr<SignatureState> DeepEkfComparator::Initiate(const Observation& obs,
                                                            const FrameContext& frame) const {
  auto s = std::make_unique<DeepEkfState>();
  s->steps.push_back(StepOf(obs, frame));
  s->prior = FilterGeoPrior({s->steps.back().get()}, &trouble_);
  s->frame = frame.frame;
  s->last_view = WithoutCamera(ViewFor(frame));
  return s;
}

std::unique_ptr<SignatureState> DeepEkfComparator::Update(const SignatureState& predicted,
                                                          const Observation& obs,
                                                          const FrameContext& frame) const {
  auto s = std::make_unique<DeepEkfState>(static_cast<const DeepEkfState&>(predicted));
  s->steps.push_back(StepOf(obs, frame));
  if (static_cast<int>(s->steps.size()) > model_->config().max_steps) {
    // The oldest step leaves the window: filter the window again (as training does).
    while (static_cast<int>(s->steps.size()) > model_->config().max_steps) s->steps.pop_front();
    std::vector<const DeepEkfStep*> history;
    for (const auto& step : s->steps) history.push_back(step.get());
    s->prior = FilterGeoPrior(history, &trouble_);
  } else {
    FilterGeoPriorStep(&s->prior, *s->steps.back(), &trouble_);  // the parent's prior, one step on
  }
  s->horizon.clear();
  s->prior_excess = {0, 0, 0, 0};
  s->encoding.reset();
  s->projection.reset();
  s->carry.reset();
  s->prior_scored = false;
  s->frame = frame.frame;
  s->last_view = WithoutCamera(ViewFor(frame));
  return s;
}

void DeepEkfComparator::Predict(SignatureState& state, const FrameContext& frame) const {
  PredictBatch({&state}, frame);
}

void DeepEkfComparator::PredictBatch(const std::vector<SignatureState*>& states,
                                     const FrameContext& frame) const {
  const DeepEkfFrameView& view = ViewFor(frame);
  const DeepEkfConfig& cfg = model_->config();
  std::vector<DeepEkfState*> to_encode, to_project;
  for (SignatureState* base : states) {
    auto& s = static_cast<DeepEkfState&>(*base);
    if (s.frame != frame.frame) {
      s.horizon.push_back(DecoderFeatures(s.anchor(), s.prior, view, &s.last_view,
                                          static_cast<int>(s.horizon.size()) + 1, &trouble_,
                                          &s.prior_excess));
      s.last_view = WithoutCamera(view);
      s.frame = frame.frame;
    }
    s.projection.reset();
    s.prior_scored = static_cast<int>(s.steps.size()) <= options_.prior_steps && !s.horizon.empty() &&
                     PredictGeoPriorMeasurement(s.prior, view, &s.prior_z, &s.prior_S, &trouble_);
    if (s.horizon.empty()) continue;  // updated on this very frame: nothing to predict
    if (static_cast<int>(s.horizon.size()) > cfg.max_horizon) {
      ++beyond_horizon_;
      continue;
    }
    if (!s.encoding) to_encode.push_back(&s);
    to_project.push_back(&s);
  }
  if (!to_encode.empty()) {
    std::vector<TrackletInput> in(to_encode.size());
    for (size_t i = 0; i < to_encode.size(); ++i) {
      const DeepEkfState& s = *to_encode[i];
      const DeepEkfStep* previous = nullptr;
      for (const auto& step : s.steps) {
        in[i].steps.push_back(StepFeatures(s.anchor(), *step, previous, ViewOfStep(*step), &trouble_));
        in[i].embeddings.push_back(step->embedding);
        previous = step.get();
      }
    }
    const auto enc = model_->Encode(in);
    for (size_t i = 0; i < to_encode.size(); ++i) to_encode[i]->encoding = enc[i];
    encoded_ += static_cast<long>(enc.size());
  }
  if (!to_project.empty()) {
    std::vector<ProjectionInput> in(to_project.size());
    for (size_t i = 0; i < to_project.size(); ++i) {
      in[i].encoding = to_project[i]->encoding.get();
      in[i].anchor_context = to_project[i]->anchor().context.get();
      in[i].horizon = to_project[i]->horizon;
      const DecoderCarry* carry = to_project[i]->carry.get();
      if (carry && carry->steps < static_cast<int>(in[i].horizon.size())) in[i].carry = carry;
    }
    std::vector<std::shared_ptr<const DecoderCarry>> carries;
    const auto out = model_->Project(in, &carries);
    for (size_t i = 0; i < to_project.size(); ++i) {
      to_project[i]->projection = out[i];
      to_project[i]->carry = carries[i];
    }
    projected_ += static_cast<long>(out.size());
  }
}

bool DeepEkfComparator::InGate(const DeepEkfState& s, const Observation& obs,
                               const FrameContext& frame, CandidateInput* input,
                               Features* keep) const {
  if (!s.projection || s.frame != frame.frame) return false;
  const DeepEkfStep& anchor = s.anchor();
  const std::array<float, 4> t = BoxTarget(anchor, obs.detection.box);
  const LatentGaussian& p = *s.projection;
  double d2 = 0;
  for (int i = 0; i < 2; ++i) {
    const double var = std::exp(double(p.box_log_var[size_t(i)])) + options_.gate_floor * options_.gate_floor;
    const double r = double(t[size_t(i)]) - double(p.box_mean[size_t(i)]);
    d2 += r * r / var;
  }
  if (!std::isfinite(d2)) {
    ++non_finite_scores_;
    return false;
  }
  if (d2 > std::min(options_.gate_chi2, frame.gate_cap_chi2_dof2)) return false;
  const DeepEkfFrameView& view = ViewFor(frame);
  DeepEkfStep det = MakeStep(obs.detection, view);
  *keep = FeaturesOf(obs, frame);
  input->encoding = s.encoding.get();
  input->step = StepFeatures(anchor, det, &anchor, view, &trouble_);
  input->embedding = keep->embedding.get();
  input->context = keep->context.get();
  input->decoder = DecoderFeatures(anchor, s.prior, view, nullptr, 0, &trouble_);
  return true;
}

Score DeepEkfComparator::Compare(const SignatureState& state, const Observation& obs,
                                 const FrameContext& frame) const {
  std::vector<Score> scores;
  CompareBatch({&state}, {obs}, {ComparePair{0, 0}}, frame, &scores);
  return scores[0];
}

void DeepEkfComparator::CompareBatch(const std::vector<const SignatureState*>& states,
                                     const std::vector<Observation>& observations,
                                     const std::vector<ComparePair>& pairs,
                                     const FrameContext& frame, std::vector<Score>* scores) const {
  scores->assign(pairs.size(), Score{});
  std::vector<CandidateInput> in;
  std::vector<Features> keep;
  std::vector<size_t> at;
  in.reserve(pairs.size());
  keep.reserve(pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) {
    const auto& s = static_cast<const DeepEkfState&>(*states[size_t(pairs[k].state)]);
    if (s.prior_scored && s.frame == frame.frame) {
      // The geo EKF prior's score (GeoEkfComparator::Compare over the same detections).
      (*scores)[k] = FootMeasurementScore(s.prior_z, s.prior_S,
                                          observations[size_t(pairs[k].observation)].detection.box,
                                          frame, GeoEkfOptions{}.gate_chi2);
      ++prior_compared_;
      continue;
    }
    CandidateInput c;
    Features f;
    if (!InGate(s, observations[size_t(pairs[k].observation)], frame, &c, &f)) {
      (*scores)[k].in_gate = false;
      continue;
    }
    in.push_back(c);
    keep.push_back(std::move(f));
    // The input points into keep's vectors: re-point after a possible reallocation.
    in.back().embedding = keep.back().embedding.get();
    in.back().context = keep.back().context.get();
    at.push_back(k);
  }
  if (in.empty()) return;
  const auto latent = model_->EncodeCandidates(in);
  compared_ += static_cast<long>(in.size());
  for (size_t i = 0; i < at.size(); ++i) {
    const auto& s = static_cast<const DeepEkfState&>(*states[size_t(pairs[at[i]].state)]);
    const BoundingBox& box = observations[size_t(pairs[at[i]].observation)].detection.box;
    const double ll_latent = LatentLogLikelihood(latent[i], *s.projection);
    const double ll_box = BoxLogLikelihood(s, BoxTarget(s.anchor(), box));
    Score& sc = (*scores)[at[i]];
    if (!std::isfinite(ll_latent) || !std::isfinite(ll_box)) {
      ++non_finite_scores_;
      sc.in_gate = false;
      continue;
    }
    sc.log_likelihood =
        Llr(ll_latent, ll_box, s.anchor(), static_cast<int>(s.horizon.size()), frame);
    sc.log_likelihood_null = 0;
  }
}

bool DeepEkfComparator::PredictedBox(const SignatureState& state, BoundingBox* box) const {
  const auto& s = static_cast<const DeepEkfState&>(state);
  if (!s.projection) return false;
  // The head's mean is a residual on the clamped prior: the clamp's excess goes back on.
  std::array<float, 4> t = s.projection->box_mean;
  for (size_t i = 0; i < 4; ++i) t[i] += s.prior_excess[i];
  *box = BoxFromTarget(s.anchor(), t);
  return std::isfinite(box->x_px) && std::isfinite(box->y_px) && std::isfinite(box->w_px) &&
         std::isfinite(box->h_px);
}

bool DeepEkfComparator::OutputBox(const SignatureState& state, BoundingBox* box) const {
  const auto& s = static_cast<const DeepEkfState&>(state);
  // The frame's prior box (decoder features 8-11 of the horizon's last frame, the one projected).
  if (!options_.prior_box || !s.projection || s.horizon.empty() ||
      !(s.horizon.back()[kDecoderPriorKnown] > 0.5f))
    return PredictedBox(state, box);
  std::array<float, 4> t;
  for (int i = 0; i < 4; ++i)
    t[size_t(i)] = s.horizon.back()[size_t(kDecoderPriorBox + i)] + s.prior_excess[size_t(i)];
  *box = BoxFromTarget(s.anchor(), t);
  return std::isfinite(box->x_px) && std::isfinite(box->y_px) && std::isfinite(box->w_px) &&
         std::isfinite(box->h_px);
}

bool DeepEkfComparator::GateRegion(const SignatureState& state, const FrameContext& frame,
                                   BoundingBox* region) const {
  const auto& s = static_cast<const DeepEkfState&>(state);
  if (s.prior_scored && s.frame == frame.frame)
    return FootGateRegion(s.prior_z, s.prior_S,
                          std::min(GeoEkfOptions{}.gate_chi2, frame.gate_cap_chi2_dof4), region);
  if (!s.projection || s.frame != frame.frame) {
    // Every pair is out of the gate: an empty region far from the image.
    region->x_px = -1e9;
    region->y_px = -1e9;
    region->w_px = 0;
    region->h_px = 0;
    return true;
  }
  const DeepEkfStep& a = s.anchor();
  const double h0 = std::max(1.0, a.box.h_px);
  double half[2], mean[2];
  for (int i = 0; i < 2; ++i) {
    const double var = std::exp(double(s.projection->box_log_var[size_t(i)])) +
                       options_.gate_floor * options_.gate_floor;
    half[i] = std::sqrt(std::min(options_.gate_chi2, frame.gate_cap_chi2_dof2) * var);
    mean[i] = double(s.projection->box_mean[size_t(i)]);
    // BoxTarget clamps: near the clamp a centre could be mapped inside; give no region then.
    if (!std::isfinite(half[i]) || std::abs(mean[i]) + half[i] >= double(kFeatureClamp) - 1e-3)
      return false;
  }
  const double cx0 = a.box.x_px + 0.5 * a.box.w_px, cy0 = a.box.y_px + 0.5 * a.box.h_px;
  // Slightly enlarged so float rounding of BoxTarget never puts an in-gate centre outside.
  region->x_px = cx0 + (mean[0] - half[0]) * h0 - 1e-3 * h0 - 1e-6;
  region->y_px = cy0 + (mean[1] - half[1]) * h0 - 1e-3 * h0 - 1e-6;
  region->w_px = 2 * half[0] * h0 + 2e-3 * h0 + 2e-6;
  region->h_px = 2 * half[1] * h0 + 2e-3 * h0 + 2e-6;
  return true;
}

NumericalHealth DeepEkfComparator::health() const {
  NumericalHealth h;
  h.non_finite = trouble_.non_finite + non_finite_scores_;
  return h;
}

std::map<std::string, double> DeepEkfComparator::Counters() const {
  return {{"deepekf_encoded", double(encoded_)},
          {"deepekf_projected", double(projected_)},
          {"deepekf_compared", double(compared_)},
          {"deepekf_prior_compared", double(prior_compared_)},
          {"deepekf_box_sd_capped", double(box_sd_capped_)},
          {"deepekf_no_metadata_frames", double(no_metadata_frames_)},
          {"deepekf_beyond_horizon", double(beyond_horizon_)},
          {"deepekf_no_chip", double(no_chip_)},
          {"deepekf_outside_frame", double(outside_frame_)},
          {"deepekf_non_finite", double(trouble_.non_finite + non_finite_scores_)}};
}

void RegisterDeepEkfParts() {
  static std::once_flag once;
  std::call_once(once, [] {
    PartDefinition p{"deepekf", PartRole::kKinematic,
                     "DeepEKF: LSTM encoder-decoder with attention over the chip embedding and "
                     "the scene context, platform and sensor metadata; likelihood in latent space",
                     DeepEkfTable().specs(), nullptr, nullptr,
                     [](const OptionValues& v, std::string* e) { return DeepEkfTable().Read(v).IsValid(e); }};
    p.make_comparator = [](const OptionValues& v, const PartContext&) {
      return std::make_unique<DeepEkfComparator>(DeepEkfTable().Read(v));
    };
    RegisterPart(std::move(p));
    RegisterConfiguration({"mht-deepekf-ssd",
                           "track-oriented MHT, 50/50 fusion of DeepEKF (gates) and SSD",
                           "mht", "deepekf", "ssd", {}});
    RegisterConfiguration({"mht-deepekf-siamese",
                           "track-oriented MHT, 50/50 fusion of DeepEKF (gates) and Siamese CNN "
                           "re-identification (models/reid-plain.pt)",
                           "mht", "deepekf", "siamese", {}});
    RegisterConfiguration({"mht-deepekf-siamese-attn",
                           "track-oriented MHT, 50/50 fusion of DeepEKF (gates) and Siamese "
                           "re-identification with attention heads (models/reid-attn.pt)",
                           "mht", "deepekf", "siamese-attn", {}});
    RegisterConfiguration({"mht-deepekf-siamese-attn-adaptive",
                           "as mht-deepekf-siamese-attn, the two scores weighed per pair by the "
                           "adaptive fuser fitted for it (models/fuser-mht-deepekf-siamese-attn.json)",
                           "mht", "deepekf", "siamese-attn",
                           // Its weights weigh the DeepEKF's calibrated odds: with the clutter
                           // null's term the row swapped the look-alikes of edge/lookalikes on
                           // 2 of 5 seeds, refitted or not (docs/experiments.md, 2026-12-25).
                           {{"adaptive-fuser.weights", "fuser-mht-deepekf-siamese-attn.json"},
                            {"deepekf.clutter_null", "false"}},
                           "adaptive-fuser"});
  });
}

}  // namespace skytrack::tracker::learned
