#pragma once
// Greedy associator: the paper's baseline ("Greedy: EKF (non-NN)", section 5).
// Per frame:
//   1-2. the shared gate-and-score step (hypothesiser.h): predict every live track, score the
//      (track, detection) pairs in its gate region, keep the pairs in the gate with a finite llr;
//   3. assign pairs greedily by decreasing llr (ties: older track first, then detection order),
//      each track and each detection at most once;
//   4. update assigned tracks, mark the others missed (comparator Miss);
//   5. start a track from every unassigned detection;
//   6. end a track after `max_misses` + 1 consecutive missed frames (it survives gaps of up to
//      max_misses frames).
// Output (Finish): tracks with at least `min_hits` detections, ids 1.. in order of creation,
// one row per frame the track took a detection (the detection's box and score); with
// `output_predicted_on_miss` also the comparator's predicted box on missed frames that the track
// bridged (re-detected afterwards; confidence 0).
#include <memory>
#include <string>

#include "tracker/associator.h"
#include "tracker/comparator.h"
#include "tracker/options.h"

namespace skytrack::tracker {

struct GreedyOptions {
  int max_misses = 10;
  int min_hits = 3;
  bool output_predicted_on_miss = false;

  // Whether every option keeps its rule in GreedyOptionTable() (max_misses in [0, 1000],
  // min_hits in [1, 1000]); otherwise false and *error (when not null) is "KEY: VALUE: RULE" of
  // the first that does not.
  bool IsValid(std::string* error) const;
};

// The options of the "greedy" part (tracker/parts.h), what --set, a tracker file and IsValid
// check.
const OptionTable<GreedyOptions>& GreedyOptionTable();

// Throws std::invalid_argument when the options are invalid or scorer is null.
// Stats(): "frames", "tracks_started", "tracks_output", "tracks_alive", "detections",
// "assignments", "gated_pairs" and the ScoringCounters of counters.h (the shared step's
// "compare_calls", "compare_skipped", "non_finite_scores", the scorer's health
// "non_positive_definite", "non_finite" and its Counters()); tracker/README.md "Counters".
std::unique_ptr<Associator> MakeGreedyAssociator(const GreedyOptions& options,
                                                 std::unique_ptr<SignatureComparator> scorer);

}  // namespace skytrack::tracker
