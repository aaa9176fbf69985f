#pragma once
// Signature comparators (paper section 1, "Signature Comparators"; Figure 1).
//
// A comparator is a stateless model. The per-hypothesis memory it needs (a filter state, a chip
// gallery, an embedding history) lives in a SignatureState that the associator stores in each
// track-tree node, so branching a hypothesis is copying (cloning) a state. Per frame, the
// associators (greedy, MHT) call, through the one shared gate-and-score step (hypothesiser.h):
//   BeginFrame(frame)                once, first: sees every observation (detection, chip,
//                                    index) and the frame context before anything else of
//                                    the frame (a CNN embeds all chips here in one batch)
//   PredictBatch(states, frame)      once, every live hypothesis (default: Predict each)
//   GateRegion(state, frame)         per hypothesis (optional speed-up, see below)
//   CompareBatch(states, obs, pairs) once, every (hypothesis, detection) pair left after the
//                                    gate regions (default: Compare each) -> Score per pair
// and then, per branch, Update(state, obs, frame) (the child that takes the detection),
// Miss(state, frame) (the missed-detection branch) and Initiate(obs, frame) (new tracks).
// A learned model batches by overriding PredictBatch / CompareBatch (one call per frame, all
// hypotheses and all candidate pairs); the associators never change for it.
// The similarity fuser (fuser.h) is itself a comparator owning weighted children; it forwards
// BeginFrame and the batches to every child.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tracker/observation.h"

namespace skytrack::tracker {

class ReacquireAppearance;  // tracker/reacquire_appearance.h

// Result of comparing a track hypothesis with a detection.
struct Score {
  // Log-likelihood of the detection under the hypothesis (e.g. log N(innovation; 0, S)).
  double log_likelihood = 0;
  // Log-likelihood of the detection under the "not this target" alternative (clutter / new
  // target), so that log_likelihood - log_likelihood_null is the comparator's log-likelihood
  // ratio. Comparators that are naturally normalised (densities) put the clutter density here.
  double log_likelihood_null = 0;
  // False when the detection is outside the comparator's gate (e.g. Mahalanobis distance).
  bool in_gate = true;

  double llr() const { return log_likelihood - log_likelihood_null; }
};

// Per-hypothesis memory of one comparator. Cloned when a track tree branches.
class SignatureState {
 public:
  virtual ~SignatureState() = default;
  virtual std::unique_ptr<SignatureState> Clone() const = 0;
};

// Counters of numerical trouble (counted and reported, never fatal).
struct NumericalHealth {
  long non_positive_definite = 0;  // innovation covariance not PD (repaired)
  long non_finite = 0;             // NaN/inf produced and reset
};

// One (hypothesis, detection) pair of a frame: an index into the batch's states and one into
// FrameInput::observations.
struct ComparePair {
  int state = 0;
  int observation = 0;
};

class SignatureComparator {
 public:
  virtual ~SignatureComparator() = default;

  virtual std::string name() const = 0;
  // State of a new track started from this observation.
  virtual std::unique_ptr<SignatureState> Initiate(const Observation& obs,
                                                   const FrameContext& frame) const = 0;
  // Advance the state to `frame` (time update). Called once per leaf per frame.
  virtual void Predict(SignatureState& state, const FrameContext& frame) const = 0;
  // Score `obs` against a predicted state. Must not modify the state.
  virtual Score Compare(const SignatureState& state, const Observation& obs,
                        const FrameContext& frame) const = 0;
  // Measurement update: the state of the child hypothesis that takes `obs`.
  virtual std::unique_ptr<SignatureState> Update(const SignatureState& predicted,
                                                 const Observation& obs,
                                                 const FrameContext& frame) const = 0;
  // Missed detection on `frame` (state already predicted). Default: nothing changes.
  virtual void Miss(SignatureState& /*state*/, const FrameContext& /*frame*/) const {}
  // The box the hypothesis reports for output when it has no detection on this frame.
  // Default: none (the associator then reports the last detection's box or nothing).
  virtual bool PredictedBox(const SignatureState& /*state*/, BoundingBox* /*box*/) const {
    return false;
  }
  // The box written out for a frame the hypothesis missed (the associators' output rows), where
  // it may differ from the PredictedBox the associator's own decisions (P_D's field-of-view and
  // size terms, the closed loop's confirmed tracks) read. Default: PredictedBox.
  virtual bool OutputBox(const SignatureState& state, BoundingBox* box) const {
    return PredictedBox(state, box);
  }
  // Gate region of a predicted state (an optional speed-up for the associators): an
  // axis-aligned box, in pixels, that contains the centre (box.cx_px(), box.cy_px()) of every
  // detection whose Compare(predicted, obs, frame) could return in_gate == true. Contract when it
  // returns true: Compare on this state and frame has no side effects (no counter changes), and
  // a detection whose centre lies outside the closed box *region (or is not finite) gets
  // in_gate == false, so an associator may skip its Compare without changing any result. The
  // box may be larger than needed (conservative), never smaller. Default: no region (every
  // detection is compared).
  virtual bool GateRegion(const SignatureState& /*predicted*/, const FrameContext& /*frame*/,
                          BoundingBox* /*region*/) const {
    return false;
  }
  // Per-frame hook, called once per frame before any Predict, Compare, Update, Miss or Initiate
  // of that frame, with all of the frame's observations (detections, chips, Observation::index)
  // and its context. For per-frame work shared by every hypothesis: embed every detection chip
  // in one batch and cache it per Observation::index, drop the previous frame's cache. Results
  // must not depend on it being called (a comparator used without it, e.g. in a unit test,
  // computes without its cache); only its speed may. Default: nothing.
  virtual void BeginFrame(const FrameInput& /*frame*/) {}
  // Predict for every state of the batch (all live hypotheses of the frame, each once).
  // Override to run a learned motion model on all hypotheses at once; the result must equal
  // calling Predict on each. Default: a loop over Predict.
  virtual void PredictBatch(const std::vector<SignatureState*>& states,
                            const FrameContext& frame) const {
    for (SignatureState* s : states) Predict(*s, frame);
  }
  // Scores of every pair: (*scores)[k] = Compare(*states[pairs[k].state],
  // observations[pairs[k].observation], frame). Pairs come grouped by state, detections
  // ascending. Override to score all (hypothesis, detection) pairs of a frame in one batch; the
  // result must equal the loop. Default: a loop over Compare.
  virtual void CompareBatch(const std::vector<const SignatureState*>& states,
                            const std::vector<Observation>& observations,
                            const std::vector<ComparePair>& pairs, const FrameContext& frame,
                            std::vector<Score>* scores) const {
    scores->resize(pairs.size());
    for (size_t k = 0; k < pairs.size(); ++k)
      (*scores)[k] = Compare(*states[pairs[k].state], observations[pairs[k].observation], frame);
  }
  // The appearance re-acquisition reads (tracker/reacquire_appearance.h): the visual comparators'
  // features of a frame's detections. Default: none (kinematic comparators); a fuser gives its
  // first child's that has one.
  virtual const ReacquireAppearance* reacquire_appearance() const { return nullptr; }
  virtual NumericalHealth health() const { return {}; }
  // Further named counters worth reporting (e.g. "ssd_no_chip", "geo_ekf_no_metadata_frames"),
  // stable names, summed over the comparator's lifetime. Default: none.
  virtual std::map<std::string, double> Counters() const { return {}; }
};

}  // namespace skytrack::tracker
