#include "tracker/fuser.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/mot_io.h"
#include "geometry/metadata.h"

namespace skytrack::tracker {

std::unique_ptr<SignatureState> FusedState::Clone() const {
  auto c = std::make_unique<FusedState>();
  c->children.reserve(children.size());
  for (const auto& s : children) c->children.push_back(s->Clone());
  c->frames_since_update = frames_since_update;
  return c;
}

double CameraTurnDeg(const FrameMetadata* previous, const FrameMetadata* current) {
  if (!previous || !current || IsFrameWithoutMetadata(*previous) || IsFrameWithoutMetadata(*current))
    return 0;
  // Orientation only: both cameras in the local frame at the current sensor position.
  if (!(std::fabs(current->sensor_latitude_deg) <= 90) || !(std::fabs(current->sensor_longitude_deg) <= 180))
    return 0;
  const geometry::LocalFrame frame(current->sensor_latitude_deg, current->sensor_longitude_deg,
                                   current->sensor_true_altitude_m);
  const Eigen::Vector3d a = geometry::CameraFromMetadata(*previous, frame, 640, 480).OpticalAxis_W();
  const Eigen::Vector3d b = geometry::CameraFromMetadata(*current, frame, 640, 480).OpticalAxis_W();
  const double c = std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0);
  const double deg = std::acos(c) * 180.0 / M_PI;
  return std::isfinite(deg) ? deg : 0;
}

SimilarityFuser::SimilarityFuser(std::vector<Child> children,
                                 std::shared_ptr<const FusionWeightModel> model)
    : children_(std::move(children)), model_(std::move(model)) {
  if (children_.empty()) throw std::invalid_argument("SimilarityFuser: needs at least one child");
  if (model_ && (children_.size() != 2 || !children_[0].gates || children_[1].gates))
    throw std::invalid_argument("SimilarityFuser: a weight model needs a gating child and a visual one");
  for (size_t i = 0; i < children_.size(); ++i) {
    if (!children_[i].comparator)
      throw std::invalid_argument("SimilarityFuser: child " + std::to_string(i) + " is null");
    if (!std::isfinite(children_[i].weight) || children_[i].weight < 0)
      throw std::invalid_argument("SimilarityFuser: weight of child " + std::to_string(i) +
                                  " must be finite and >= 0");
  }
}

std::string SimilarityFuser::name() const {
  std::string n;
  for (const auto& c : children_) n += (n.empty() ? "" : "-") + c.comparator->name();
  return model_ ? n + "-adaptive" : n;
}

std::unique_ptr<SignatureState> SimilarityFuser::Initiate(const Observation& obs,
                                                          const FrameContext& frame) const {
  auto s = std::make_unique<FusedState>();
  for (const auto& c : children_) s->children.push_back(c.comparator->Initiate(obs, frame));
  return s;
}

void SimilarityFuser::PairWeights(const FusedState& s, const Observation& obs, double* w) const {
  if (!model_) {
    for (size_t i = 0; i < children_.size(); ++i) w[i] = children_[i].weight;
    return;
  }
  FusionConditions c;
  c.box_height_px = obs.detection.box.h_px;
  c.frames_since_update = s.frames_since_update;
  c.camera_turn_deg = camera_turn_deg_;
  model_->Weights(c, &w[0], &w[1]);
}

void SimilarityFuser::Predict(SignatureState& state, const FrameContext& frame) const {
  auto& s = static_cast<FusedState&>(state);
  for (size_t i = 0; i < children_.size(); ++i)
    children_[i].comparator->Predict(*s.children[i], frame);
}

Score SimilarityFuser::Compare(const SignatureState& state, const Observation& obs,
                               const FrameContext& frame) const {
  const auto& s = static_cast<const FusedState&>(state);
  // The pair's weights, on the stack for the usual two children (no allocation per pair).
  double small[4];
  std::vector<double> large;
  double* w = small;
  if (children_.size() > 4) {
    large.resize(children_.size());
    w = large.data();
  }
  PairWeights(s, obs, w);
  Score fused;
  fused.log_likelihood = 0;
  fused.log_likelihood_null = 0;
  fused.in_gate = true;
  // Gating children first: a pair outside the gate is not scored by the others.
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < children_.size(); ++i) {
      const Child& c = children_[i];
      if (c.gates != (pass == 0)) continue;
      const Score sc = c.comparator->Compare(*s.children[i], obs, frame);
      fused.log_likelihood += w[i] * sc.log_likelihood;
      fused.log_likelihood_null += w[i] * sc.log_likelihood_null;
      if (c.gates && !sc.in_gate) fused.in_gate = false;
    }
    if (!fused.in_gate) break;
  }
  return fused;
}

void SimilarityFuser::BeginFrame(const FrameInput& frame) {
  for (auto& c : children_) c.comparator->BeginFrame(frame);
  if (model_) {
    camera_turn_deg_ = CameraTurnDeg(previous_metadata_ ? &*previous_metadata_ : nullptr,
                                     frame.context.metadata);
    if (frame.context.metadata) previous_metadata_ = *frame.context.metadata;
    else previous_metadata_.reset();
  }
}

void SimilarityFuser::PredictBatch(const std::vector<SignatureState*>& states,
                                   const FrameContext& frame) const {
  std::vector<SignatureState*> child_states(states.size());
  for (size_t i = 0; i < children_.size(); ++i) {
    for (size_t k = 0; k < states.size(); ++k)
      child_states[k] = static_cast<FusedState&>(*states[k]).children[i].get();
    children_[i].comparator->PredictBatch(child_states, frame);
  }
}

void SimilarityFuser::CompareBatch(const std::vector<const SignatureState*>& states,
                                   const std::vector<Observation>& observations,
                                   const std::vector<ComparePair>& pairs,
                                   const FrameContext& frame, std::vector<Score>* scores) const {
  scores->assign(pairs.size(), Score{0, 0, true});
  std::vector<const SignatureState*> child_states(states.size());
  std::vector<ComparePair> in_gate_pairs;
  std::vector<size_t> in_gate_index;
  std::vector<Score> child_scores;
  // Gating children first, on every pair; the others only on the pairs still in the gate.
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<ComparePair>* batch = &pairs;
    if (pass == 1) {
      in_gate_pairs.clear();
      in_gate_index.clear();
      for (size_t k = 0; k < pairs.size(); ++k) {
        if (!(*scores)[k].in_gate) continue;
        in_gate_pairs.push_back(pairs[k]);
        in_gate_index.push_back(k);
      }
      if (in_gate_pairs.empty()) return;
      batch = &in_gate_pairs;
    }
    for (size_t i = 0; i < children_.size(); ++i) {
      const Child& c = children_[i];
      if (c.gates != (pass == 0)) continue;
      for (size_t k = 0; k < states.size(); ++k)
        child_states[k] = static_cast<const FusedState&>(*states[k]).children[i].get();
      c.comparator->CompareBatch(child_states, observations, *batch, frame, &child_scores);
      for (size_t b = 0; b < batch->size(); ++b) {
        Score& fused = (*scores)[pass == 0 ? b : in_gate_index[b]];
        const Score& sc = child_scores[b];
        double weight = c.weight;
        if (model_) {
          const ComparePair& pr = (*batch)[b];
          double w[2];
          PairWeights(static_cast<const FusedState&>(*states[size_t(pr.state)]),
                      observations[size_t(pr.observation)], w);
          weight = w[i];
        }
        fused.log_likelihood += weight * sc.log_likelihood;
        fused.log_likelihood_null += weight * sc.log_likelihood_null;
        if (c.gates && !sc.in_gate) fused.in_gate = false;
      }
    }
  }
}

std::unique_ptr<SignatureState> SimilarityFuser::Update(const SignatureState& predicted,
                                                        const Observation& obs,
                                                        const FrameContext& frame) const {
  const auto& p = static_cast<const FusedState&>(predicted);
  auto s = std::make_unique<FusedState>();
  for (size_t i = 0; i < children_.size(); ++i)
    s->children.push_back(children_[i].comparator->Update(*p.children[i], obs, frame));
  return s;
}

void SimilarityFuser::Miss(SignatureState& state, const FrameContext& frame) const {
  auto& s = static_cast<FusedState&>(state);
  for (size_t i = 0; i < children_.size(); ++i)
    children_[i].comparator->Miss(*s.children[i], frame);
  ++s.frames_since_update;
}

bool SimilarityFuser::PredictedBox(const SignatureState& state, BoundingBox* box) const {
  const auto& s = static_cast<const FusedState&>(state);
  for (size_t i = 0; i < children_.size(); ++i)
    if (children_[i].comparator->PredictedBox(*s.children[i], box)) return true;
  return false;
}

bool SimilarityFuser::OutputBox(const SignatureState& state, BoundingBox* box) const {
  const auto& s = static_cast<const FusedState&>(state);
  for (size_t i = 0; i < children_.size(); ++i)
    if (children_[i].comparator->OutputBox(*s.children[i], box)) return true;
  return false;
}

bool SimilarityFuser::GateRegion(const SignatureState& predicted, const FrameContext& frame,
                                 BoundingBox* region) const {
  const auto& s = static_cast<const FusedState&>(predicted);
  bool any = false;
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  // Intersect the gating children's boxes; any gating child without a region: no region.
  for (size_t i = 0; i < children_.size(); ++i) {
    if (!children_[i].gates) continue;
    BoundingBox r;
    if (!children_[i].comparator->GateRegion(*s.children[i], frame, &r)) return false;
    if (!any) {
      x0 = r.x_px, y0 = r.y_px, x1 = r.x_px + r.w_px, y1 = r.y_px + r.h_px;
      any = true;
    } else {
      x0 = std::max(x0, r.x_px), y0 = std::max(y0, r.y_px);
      x1 = std::min(x1, r.x_px + r.w_px), y1 = std::min(y1, r.y_px + r.h_px);
    }
  }
  if (!any) return false;
  region->x_px = x0;
  region->y_px = y0;
  region->w_px = std::max(0.0, x1 - x0);
  region->h_px = std::max(0.0, y1 - y0);
  return true;
}

NumericalHealth SimilarityFuser::health() const {
  NumericalHealth h;
  for (const auto& c : children_) {
    const NumericalHealth ch = c.comparator->health();
    h.non_positive_definite += ch.non_positive_definite;
    h.non_finite += ch.non_finite;
  }
  return h;
}

std::map<std::string, double> SimilarityFuser::Counters() const {
  std::map<std::string, double> out;
  for (const auto& c : children_)
    for (const auto& [k, v] : c.comparator->Counters()) out[k] += v;
  return out;
}

std::unique_ptr<SimilarityFuser> MakeKinematicVisualFuser(
    std::unique_ptr<SignatureComparator> kinematic, std::unique_ptr<SignatureComparator> visual,
    double kinematic_weight, double visual_weight) {
  std::vector<SimilarityFuser::Child> children;
  children.push_back({std::move(kinematic), kinematic_weight, true});
  children.push_back({std::move(visual), visual_weight, false});
  return std::make_unique<SimilarityFuser>(std::move(children));
}

const ReacquireAppearance* SimilarityFuser::reacquire_appearance() const {
  for (const Child& c : children_)
    if (const ReacquireAppearance* a = c.comparator->reacquire_appearance()) return a;
  return nullptr;
}

}  // namespace skytrack::tracker
