#pragma once
// Track-oriented multiple hypothesis tracking (MHT), after Kim, Li, Ciptadi and Rehg, "Multiple
// Hypothesis Tracking Revisited", ICCV 2015 (MHT-DAM) and Blackman, "Multiple hypothesis tracking
// for multiple target tracking", IEEE AES Magazine 19(1), 2004.
//
// One track tree per potential target, rooted at a detection. Every frame each leaf (a track
// hypothesis) is predicted once and branches to every detection inside its gate and to a
// missed-detection branch. A leaf's score is its cumulative log-likelihood ratio (target vs
// clutter, Blackman 2004 eqs. 5-9; Kim and Rehg 2015 eq. 2):
//   L(root)        = log_new_target_vs_clutter                        (log beta_NT / beta_FT)
//   L(k) = L(k-1) + log P_D + llr_k     when the leaf takes a detection, llr_k = Score::llr() of
//                                        the injected (fused kinematic + visual) comparator, whose
//                                        log_likelihood_null carries the clutter density;
//   L(k) = L(k-1) + log(1 - P_D)        when the leaf misses;
//   (P_D lower where the leaf's predicted box leaves the image: MhtOptions::field_of_view_pd)
//   L(k) = L(k-1)                        once the track has ended (max_consecutive_misses).
// The best global hypothesis is the maximum weighted independent set (MWIS) of the conflict graph
// whose nodes are the leaves with a positive score (a leaf with L <= 0 can never raise the weight
// of an independent set, so it is left out: dropping it from any optimal set keeps it optimal),
// whose edges join leaves of the same tree and leaves that share a detection in any frame. It is
// solved exactly per connected component (cluster) by branch and bound (mwis.h), within a
// per-frame work budget; past the budget a cluster takes the greedy + 1-swap solution (counted).
// N-scan pruning then fixes every decision older than N frames (see MhtOptions::n_scan).
#include <memory>
#include <string>

#include "tracker/associator.h"
#include "tracker/comparator.h"
#include "tracker/options.h"

namespace skytrack::tracker::mht {

struct MhtOptions {
  // N-scan pruning depth in frames (Kim and Rehg 2015 section 2.4). After the global hypothesis of
  // frame k, each tree in it keeps only the leaves that share the selected leaf's ancestor at
  // frame k - N; a tree not in it keeps the leaves that share its best leaf's ancestor (MHT-DAM),
  // where "best" skips leaves whose frame k - N detection was already fixed by another tree (such
  // a tree is deleted when no leaf is left). 0 decides every frame at once.
  int n_scan = 3;
  // At most this many leaves per tree; the lowest-scoring are dropped after branching, except
  // that every child of the tree's leaf in the last global hypothesis is kept (so the last
  // global hypothesis can always be extended, e.g. by a miss, rather than forced into a swap
  // when the local cap fills with branches that take neighbours' detections).
  int max_leaves_per_tree = 16;
  // Score-ratio pruning (Blackman 2004, "hypothesis pruning"): after branching, a tree also
  // drops every child whose score is more than prune_llr below its best child's (a likelihood
  // ratio of exp(-prune_llr) against it), except the children of its leaf in the last global
  // hypothesis (as above). In a crowd most trees then keep a few leaves instead of
  // max_leaves_per_tree, and the conflict graph's clusters (the global hypothesis' cost) shrink
  // with them. 0: off (only max_leaves_per_tree bounds a tree).
  double prune_llr = 8;
  // ... and only on a frame after one that ended with more than this many leaves (0: every
  // frame): a scene that stays below it is tracked exactly as without pruning, a crowd is pruned.
  // 500 is above every frame of the shipped, edge and closed-loop scenarios over their seeds
  // (at most about 320 leaves), so their tracks are byte for byte those without pruning; a crowd
  // of 10 walkers with 10 false alarms a frame exceeds it (docs/experiments.md, 2026-12-24,
  // "Where the time goes").
  int prune_above_leaves = 500;
  // Once on, pruning stays on while the frame's leaves exceed this fraction of
  // prune_above_leaves (hysteresis): a crowd pruned to just below the threshold would otherwise
  // branch unpruned on the next frame (and, with crowd_gate_probability, with the comparators'
  // wide gates), and the leaves swing between the two. 1: on only after a frame above it.
  double prune_release_fraction = 0.5;
  // On the frames pruning applies every gating comparator gates at no more than this
  // probability (its chi-square quantile for the comparator's degrees of freedom,
  // FrameContext::gate_cap_*): in a crowd a wide gate mostly adds branches to neighbours'
  // detections; each comparator's own gate, sized for a lone target's manoeuvres, applies again
  // when pruning ends. 1: off (the comparators' own gates on every frame). Opt-in: 0.8 raised
  // the pixel-EKF rows' HOTA on dense crowds of walkers by 0.02-0.13 and cut their time, but on
  // heavy clutter (15-30 false alarms a frame) it lost fast cars and a zooming target
  // (docs/experiments.md, 2026-12-25, "The pixel EKF's gate under crowds").
  double crowd_gate_probability = 1.0;
  // Probability that a target is detected in a frame, P_D.
  double detection_probability = 0.9;
  // Field of view (Blackman 2004: P_D is zero outside the sensor's coverage): a leaf whose
  // predicted box (the comparator's PredictedBox) lies partly outside the image has
  //   P_D(leaf) = max(min_detection_probability, P_D * f),  f = share of the box inside the image,
  // in both its detection and its miss branches. A track whose prediction has left the image then
  // neither pays for its misses nor takes clutter near the edge for want of its own detection; a
  // prediction wholly inside the image (or none) keeps P_D. false: P_D everywhere.
  bool field_of_view_pd = true;
  // The floor of that P_D, at most detection_probability.
  double min_detection_probability = 0.01;
  // A small target is detected less often: with A the leaf's predicted box area inside the image
  // (px^2) and A_half this option, P_D(leaf) is also multiplied by A / (A + A_half) (in both its
  // detection and its miss branches; floored as above), so that a miss of a target of a few
  // pixels costs less than one of a large target. The simulator's detector has this form in the
  // visible pixel count (sim/pipeline/detector.h); docs/experiments.md, "The detection
  // probability the MHT assumes". 0: off (P_D does not depend on the size). The default, 150 px^2
  // (half of P_D for an 8 x 19 px person box, 0.9 of it for 25 x 60 px), was chosen on scenes
  // outside the repository (the entry's table; 50, 150 and 300 within 0.016 HOTA of each other there).
  double detection_half_area_px2 = 150;
  // P_D learnt on each hypothesis from its own path (a Beta prior of this many frames at the
  // P_D above, updated by the path's detections and its frames in view since the tree's first
  // detection, each frame weighted by its share in view): P_D(leaf) = min(detection_probability,
  // (hits + k * P_D0) / (frames_in_view + k)) times the field-of-view share, with P_D0 the
  // detection_probability and size term above. A target that the detector finds in every frame
  // keeps the full P_D whatever its size, and one it finds in half the frames pays less for a
  // miss (log(1 - 0.45) = -0.6 against -2.3 at 0.9). 0: off (the prior alone), the default: a rate learnt from independent draws
  // prices a scripted gap or an occlusion of a target found in every frame before it at the full
  // P_D (two_runners_road, mht-ekf HOTA 0.465 -> 0.378 at 10 frames; docs/experiments.md, "The
  // detection probability the MHT assumes", for every row and suite).
  double detection_rate_prior_frames = 0;
  // log(beta_NT / beta_FT): new-target density over clutter density; the score of a new tree.
  // 0 means a single detection is as likely a new target as clutter.
  double log_new_target_vs_clutter = 0.0;
  // A tree is confirmed once its leaf in the best global hypothesis has score >= confirm_score
  // and >= confirm_hits detections (the root counts). Only trees that were ever confirmed appear
  // in the output.
  // Defaults for the pixel EKF (llr about +15 per well-predicted detection, a few for clutter
  // that happens to fall in a young track's wide gate) and its 50/50 fusion with SSD.
  double confirm_score = 25.0;
  int confirm_hits = 4;
  // A leaf that has missed this many consecutive frames ends its track on the next miss: the
  // ended leaf takes no more detections and keeps its score (track termination, so the global
  // hypothesis never has to hand such a tree another target's detection to keep its score); a
  // tree whose leaves have all ended is retired. Must be >= 10 for a target that is unseen for
  // 10 frames to keep its id; 20 leaves room for the missed detections around such a gap when
  // the target is small (about half of them at 10 px tall, detector model of docs/scenarios.md).
  int max_consecutive_misses = 20;
  // A tree that was never confirmed is deleted once its best leaf score is below this.
  double tentative_delete_score = -4.0;
  // Per-frame budget of the exact global-hypothesis solver. Clusters are solved smallest first;
  // once a budget is spent, the current and the remaining clusters keep their greedy-by-weight +
  // 1-swap local-search solution; each such cluster counts one in Stats()["mwis_fallbacks"].
  // Two budgets, whichever trips first:
  //  - solver_node_budget: work, in branch-and-bound nodes per frame. This is the one that
  //    normally trips; it is deterministic, so the same sequence gives the same tracks on every
  //    machine. What 5000 nodes cost in time: bench_tracker's BM_Mht/targets:100 counters
  //    solver_nodes_per_frame and solver_time_max_ms (bench/README.md).
  //  - solver_budget_ms: wall clock per frame, milliseconds (0, the default: none). An
  //    opt-in real-time safety net for live use: when it trips, outputs depend on machine speed
  //    (a sanitizer build, a loaded machine), so it is off unless asked for; the node budget
  //    already bounds the work per frame.
  int64_t solver_node_budget = 5000;
  double solver_budget_ms = 0.0;
  // A cluster with more positive leaves than this is not searched exactly at all: it is solved
  // by greedy + 1-swap followed by local search (MwisSolver::SolveLocal: windows of
  // local_window_trees neighbouring trees re-solved exactly, at most local_window_nodes
  // branch-and-bound nodes each), as is every cluster after the node budget ran out. The exact
  // search of a crowd's cluster (hundreds of leaves, every node a bound over all of them) almost
  // never finishes within the budget, so its nodes bought nothing: bench_crowd at 40 walkers +
  // 10 false alarms spent 14 ms a frame there and then took greedy (docs/experiments.md,
  // 2026-12-24, "The solver under crowds"). 250 is above every cluster of the shipped and edge
  // scenarios over their seeds (at most about 160 leaves), whose tracks therefore stay those
  // of the exact search. Clusters so handled count in Stats()["mwis_local"] (and in
  // "mwis_fallbacks", as not proved optimal); "mwis_local_improved" counts the windows that
  // raised a cluster's weight.
  int exact_cluster_leaves = 250;
  int local_window_trees = 8;
  int64_t local_window_nodes = 200;
  // Whether Finish() also outputs the frames on which a track's best path missed between two
  // of its detections (bridged misses; misses after a track's last detection are never
  // output). Their rows have confidence 0. Default true: a track has a box on every frame
  // from its first detection to its last (what EAO and the MOT metrics score); false: only
  // the frames with a detection.
  bool output_missed_frames = true;
  // The box of such a row. false: the comparator's PredictedBox at that frame (open loop from
  // the detection before the gap; a frame where it gives none is left out). true: that
  // prediction plus the gap's closing error (the detection after the gap minus the
  // prediction there) times the fraction of the gap elapsed, so the bridge meets the detection
  // at the end and keeps the frame-to-frame motion the comparator predicts (camera motion,
  // through the metadata); without a prediction, linear between the detections either side
  // (and the prediction alone where the detection after the gap has none to compare with).
  // The output is written after the whole sequence, so the detection after the gap is known.
  bool bridge_to_next_detection = true;
  // Only gaps of at most this many frames are output. A longer gap is more often the target
  // hidden or out of view (no truth to match) or held meanwhile by another track (during a
  // slew the pixel EKF's track may coast at the old place while a new track follows the
  // target) than a run of missed detections, so its boxes would be false positives.
  int max_bridged_misses = 10;

  // Whether every option keeps its rule: its range in MhtOptionTable() (the ranges `skytrack
  // trackers` lists), then min_detection_probability <= detection_probability. Otherwise false
  // and *error (when not null) is the first broken rule, "n_scan: 99: must be in [0, 15]" or
  // "min_detection_probability, detection_probability: 0.95, 0.9: min_detection_probability
  // must be <= detection_probability".
  bool IsValid(std::string* error) const;
};

// The options of the "mht" part (tracker/parts.h): key, type, range, default and text of each,
// what --set, a tracker file and IsValid check.
const OptionTable<MhtOptions>& MhtOptionTable();

// The MHT associator. `scorer` is the (usually fused) signature comparator; throws
// std::invalid_argument when the options are invalid or scorer is null. Predicting, gating and
// scoring go through the shared step (tracker/hypothesiser.h), once per frame. Every leaf is compared
// with every detection of the frame whose centre lies in the leaf's gate region
// (SignatureComparator::GateRegion, found through a per-frame index of detection centres sorted
// by x), or with every detection when the comparator gives no region; the pairs left out are
// exactly pairs the comparator would put outside its gate, so the output is the same either way
// (the fuser also skips its visual children outside the kinematic gate). Finish() may
// be called more than once (same rows); ProcessFrame after Finish throws std::logic_error. Output ids are tree ids
// (1-based, in order of creation, stable across frames). Finish() returns, for every tree that
// was ever confirmed, the boxes of its final best path (the detections it took; see
// output_missed_frames). Stats(): "frames", "trees" (alive now), "trees_created",
// "trees_confirmed", "hypotheses_mean" / "hypotheses_max" (leaves per frame), "clusters_mean",
// "clusters_max", "cluster_leaves_max", "mwis_exact", "mwis_fallbacks" (clusters solved exactly
// / approximately), "mwis_local", "mwis_local_improved" (see exact_cluster_leaves), "solver_time_total_ms", "solver_time_max_ms" and the ScoringCounters of
// tracker/counters.h (the shared step's "compare_calls", "compare_skipped", "non_finite_scores",
// the scorer's health "non_positive_definite", "non_finite" and its Counters());
// tracker/README.md "Counters".
std::unique_ptr<Associator> MakeMhtAssociator(const MhtOptions& options,
                                              std::unique_ptr<SignatureComparator> scorer);

}  // namespace skytrack::tracker::mht
