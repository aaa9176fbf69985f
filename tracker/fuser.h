#pragma once
// Similarity fuser (paper section 1 and Figure 1): itself a SignatureComparator that owns weighted
// child comparators and combines their scores into one.
//
//   log_likelihood      = sum_i w_i log_likelihood_i
//   log_likelihood_null = sum_i w_i log_likelihood_null_i     (so llr = sum_i w_i llr_i)
//   in_gate             = AND over the children marked `gates` (the kinematic ones); children
//                         that do not gate (visual) are not evaluated for pairs outside the gate.
// With no gating child every pair is in the gate. The state is the list of the children's states.
// The paper's configurations weigh kinematic and visual 50/50 (docs/architecture.md
// "Tracker configurations").
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tracker/comparator.h"

namespace skytrack::tracker {

class FusedState final : public SignatureState {
 public:
  std::unique_ptr<SignatureState> Clone() const override;
  std::vector<std::unique_ptr<SignatureState>> children;
  int frames_since_update = 0;  // Miss calls since Initiate or the last Update
};

// What an adaptive fuser's weights may depend on at a (hypothesis, detection) pair: all things
// the tracker sees.
struct FusionConditions {
  double box_height_px = 0;      // the detection's box height
  int frames_since_update = 0;   // the hypothesis' missed frames since its last detection
  double camera_turn_deg = 0;    // the optical axis' turn since the previous frame (metadata)
};

// The angle between the optical axes of two metadata rows' cameras (geometry/metadata.h),
// degrees; 0 when either row is null or a frame without metadata.
double CameraTurnDeg(const FrameMetadata* previous, const FrameMetadata* current);

// Per-pair weights of a kinematic (first) and a visual (second) child.
class FusionWeightModel {
 public:
  virtual ~FusionWeightModel() = default;
  // Both finite and >= 0.
  virtual void Weights(const FusionConditions& c, double* kinematic, double* visual) const = 0;
};

class SimilarityFuser final : public SignatureComparator {
 public:
  struct Child {
    std::unique_ptr<SignatureComparator> comparator;
    double weight = 0.5;  // finite, >= 0
    bool gates = false;   // true for kinematic comparators
  };

  // Throws std::invalid_argument when there are no children, a child is null or a weight is
  // negative or not finite. With a weight model (adaptive fusion) there must be two children,
  // the first gating: every pair is then weighed by model->Weights of its conditions instead of
  // the children's fixed weights.
  explicit SimilarityFuser(std::vector<Child> children,
                           std::shared_ptr<const FusionWeightModel> model = nullptr);

  // name: children's names joined by '-', e.g. "ekf-ssd" (as in the configuration names), and
  // "-adaptive" after them with a weight model.
  std::string name() const override;
  std::unique_ptr<SignatureState> Initiate(const Observation& obs,
                                           const FrameContext& frame) const override;
  void Predict(SignatureState& state, const FrameContext& frame) const override;
  Score Compare(const SignatureState& state, const Observation& obs,
                const FrameContext& frame) const override;
  // Forwarded to every child, in order.
  void BeginFrame(const FrameInput& frame) override;
  // Each child's PredictBatch on its own states.
  void PredictBatch(const std::vector<SignatureState*>& states,
                    const FrameContext& frame) const override;
  // Each gating child's CompareBatch on every pair, then each other child's on the pairs still in
  // the gate: the same scores (same sums in the same order) as Compare pair by pair.
  void CompareBatch(const std::vector<const SignatureState*>& states,
                    const std::vector<Observation>& observations,
                    const std::vector<ComparePair>& pairs, const FrameContext& frame,
                    std::vector<Score>* scores) const override;
  std::unique_ptr<SignatureState> Update(const SignatureState& predicted, const Observation& obs,
                                         const FrameContext& frame) const override;
  void Miss(SignatureState& state, const FrameContext& frame) const override;
  // The intersection of the gating children's regions (a pair outside any of them is outside
  // the fused gate, and the other children are not compared outside the gate). False when there
  // is no gating child or a gating child has no region. An empty intersection is returned as a
  // zero-width (or zero-height) box at the larger lower edge (conservative).
  bool GateRegion(const SignatureState& predicted, const FrameContext& frame,
                  BoundingBox* region) const override;
  // The first child (in order) that has a predicted box.
  bool PredictedBox(const SignatureState& state, BoundingBox* box) const override;
  bool OutputBox(const SignatureState& state, BoundingBox* box) const override;
  // The first child (in order) that has one.
  const ReacquireAppearance* reacquire_appearance() const override;
  // Sums of the children's counters.
  NumericalHealth health() const override;
  std::map<std::string, double> Counters() const override;

  int num_children() const { return static_cast<int>(children_.size()); }
  const SignatureComparator& child(int i) const { return *children_.at(i).comparator; }
  double weight(int i) const { return children_.at(i).weight; }

 private:
  // The weight of child i for this pair: its fixed weight, or the model's.
  void PairWeights(const FusedState& s, const Observation& obs, double* w) const;

  std::vector<Child> children_;
  std::shared_ptr<const FusionWeightModel> model_;
  double camera_turn_deg_ = 0;              // of the frame begun (BeginFrame)
  std::optional<FrameMetadata> previous_metadata_;
};

// The paper's kinematic + visual fusion: `kinematic` gates, both weighted (default 0.5 / 0.5).
std::unique_ptr<SimilarityFuser> MakeKinematicVisualFuser(
    std::unique_ptr<SignatureComparator> kinematic, std::unique_ptr<SignatureComparator> visual,
    double kinematic_weight = 0.5, double visual_weight = 0.5);

}  // namespace skytrack::tracker
