#pragma once
// The calibration of re-acquisition (tracker/reacquire_stage.h; docs/trackers.md
// "Re-acquisition"): from a tracklet dataset (`skytrack dataset tracklets --images`, randomized
// scenes, never the test scenes), pairs of (lost identity, returning candidate) are cut from the
// truth-linked detections of each entity, scored as the stage scores them, and two things are
// fitted per appearance (the visual parts "ssd", "siamese", "siamese-attn", and "none"):
//   - the appearance map llr(d) = a + b d: a logistic regression of "same entity" on the
//     distance d, with the pair's kinematic llr as an offset (weight 1, as the store adds them)
//     and the two classes weighted equally, so a + b d is the appearance's log-likelihood ratio
//     given the kinematics at equal priors (clamped to +-max_abs_llr);
//   - the threshold of the total score (kinematic llr + appearance llr): the smallest value
//     >= 0 above which at most max_false_accept of the different-entity pairs in the gate score.
// Events: in every sequence, every event_spacing_s from 2 s on, a time t0 and a gap drawn uniformly
// in [min_gap_s, max_gap_s] (the run's seeded generator): every entity with min_hits detections up
// to t0, the last within in_view_s of t0, is lost at t0 (LostIdentityOf of its detections up to
// t0); every entity whose first min_hits detections from t0 + gap on lie within
// max_candidate_span_s is a candidate (NewTrackOf): a returning one when it was lost, a new
// target otherwise (it appeared meanwhile). The appearance map is fitted on the fit events' pairs
// in the gate (same class, in reach; "same" when candidate and identity are one entity). The
// threshold (0, 0.25, ..., 15) and the ambiguity margin (0 ... 8) are the pair of the largest
// net gain, right minus wrong re-acquisitions (a false and a missed re-acquisition cost the same:
// the Bayes decision at equal costs), when the fit events are replayed through an IdentityStore
// (its gate, one-to-one assignment, margin), among the pairs whose re-acquisitions are right at
// least min_precision of the time (right: the candidate took its own identity; wrong: another's,
// or a new target took one). Figures of both splits: precision, recall (right / returning candidates),
// counts, and the AUCs of the pairs.
// Fit on the dataset's train and validation sequences; held-out figures on its test split.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "tracker/reacquire.h"

namespace skytrack::learn {

struct ReacquireCalibrationOptions {
  std::string data_dir;                  // the tracklet dataset (with images)
  std::string models_dir;                // "": the default models directory
  std::vector<std::string> appearances = {"ssd", "siamese", "siamese-attn"};
  uint64_t seed = 1;
  double event_spacing_s = 5.0;
  double min_gap_s = 3.0, max_gap_s = 15.0;
  double in_view_s = 0.5;
  double max_candidate_span_s = 3.0;
  double min_precision = 0.6;
  double max_abs_llr = 10.0;
  tracker::ReacquireOptions reacquire;   // gate, gallery, min_hits (the part's defaults)
  bool progress = false;
};

// The events of one split replayed through the store at the chosen threshold.
struct ReacquireReplayFigures {
  long events = 0, returning = 0, new_targets = 0;
  long correct = 0, swapped = 0, new_taken = 0;
  double precision = 1, recall = 0;
};

// Held-out (or fit) figures of one appearance.
struct ReacquirePairFigures {
  long positives = 0, negatives = 0;     // pairs in the gate
  double auc_appearance = 0;             // P(d_same < d_different), ties half
  double auc_total = 0;                  // the same for the total score (higher is same)
  ReacquireReplayFigures replay;
};

struct ReacquireCalibrationResult {
  // The file's "maps" (tracker/reacquire_stage.h ReadReacquireCalibration).
  std::map<std::string, double> a, b, threshold, margin;
  std::map<std::string, long> net;           // the fit events' net gain at the chosen pair
  // Appearances that did not beat kinematics alone on the fit events: their map is "none"'s.
  std::vector<std::string> appearance_unused;
  std::map<std::string, ReacquirePairFigures> fit, held_out;
  long sequences_fit = 0, sequences_held_out = 0;
};

// InputError on a dataset without images or not a tracklet dataset.
ReacquireCalibrationResult CalibrateReacquire(const ReacquireCalibrationOptions& options);

// The calibration file (format "skytrack-reacquire-calibration", version 1): "maps" and a "card"
// holding `card` verbatim plus the figures.
nlohmann::json ReacquireCalibrationJson(const ReacquireCalibrationOptions& options,
                                        const ReacquireCalibrationResult& result,
                                        const nlohmann::json& card);

}  // namespace skytrack::learn
