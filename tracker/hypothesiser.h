#pragma once
// The one gate-and-score step every associator calls once per frame (Stone Soup's Hypothesiser):
// given the frame and the live hypotheses' states, it
//   1. calls the comparator's per-frame hook, BeginFrame(frame);
//   2. predicts every state to the frame, PredictBatch(states, frame);
//   3. takes, per state, the detections whose centre lies in the comparator's GateRegion (all of
//      them when it gives none), through a per-frame index of detection centres (gate_index.h);
//   4. scores those pairs in one CompareBatch call;
//   5. keeps the pairs in the gate with a finite log-likelihood ratio.
// The pairs left out in 3 are pairs the comparator would put outside its gate (comparator.h), so
// the result is the same with or without a region; only the counters differ.
#include <vector>

#include "tracker/comparator.h"
#include "tracker/gate_index.h"
#include "tracker/observation.h"

namespace skytrack::tracker {

// A detection in a hypothesis' gate: indices into the step's states and the frame's observations.
struct GatedPair {
  int state = 0;
  int observation = 0;
  Score score;  // in_gate, finite llr()
};

// Lifetime counters of the step (reported by the associators under these names).
struct HypothesiserCounters {
  long compare_calls = 0;      // pairs scored (CompareBatch entries)
  long compare_skipped = 0;    // pairs outside a state's gate region, not scored
  long non_finite_scores = 0;  // pairs in the gate whose llr() was not finite, dropped
};

class Hypothesiser {
 public:
  // `comparator` is not owned and must outlive the hypothesiser.
  explicit Hypothesiser(SignatureComparator* comparator);

  // The step of one frame; call it exactly once per frame, before the associator touches the
  // comparator otherwise on that frame (Update, Miss, Initiate come after), also when there are
  // no states (the comparator's BeginFrame still sees the frame's detections). `states` are
  // predicted in place. *pairs: the gated pairs, grouped by state in the order of `states`,
  // detections ascending within a state.
  // `gate_probability_cap` < 1: steps 2-4 see the frame's context with its gate caps
  // (FrameContext::gate_cap_chi2_dof2/4) at the chi-square quantiles of that probability (2 and
  // 4 dof), so every gating comparator gates at no more than it; 1: the comparators' own gates.
  void Hypothesise(const FrameInput& frame, const std::vector<SignatureState*>& states,
                   std::vector<GatedPair>* pairs, double gate_probability_cap = 1.0);

  const HypothesiserCounters& counters() const { return counters_; }

 private:
  SignatureComparator* comparator_;
  HypothesiserCounters counters_;
  // Scratch, kept between frames to avoid reallocation.
  DetectionCentreIndex centre_index_;
  double cap_probability_ = 1.0, cap_dof2_ = 0, cap_dof4_ = 0;  // the last cap's quantiles
  std::vector<int> in_region_;
  std::vector<const SignatureState*> const_states_;
  std::vector<ComparePair> candidates_;
  std::vector<Score> scores_;
};

}  // namespace skytrack::tracker
