#pragma once
// The per-event scorecard: for each event of SEQ/events.csv, what became of each concerned
// entity's identity across it, by the CLEAR MOT matching (clear.h); then counts per event kind
// and per parameter bin. Definitions: docs/metrics.md "Per-event scorecard".
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/types.h"
#include "eval/evaluate.h"
#include "eval/results.h"
#include "eval/sequence.h"

namespace skytrack::eval {

struct ScorecardOptions {
  // "Before" is the last matched frame in first_frame - look_back .. first_frame - 1; "after"
  // the first matched frame in last_frame + 1 .. last_frame + look_ahead, which also closes the
  // window in which id switches and new tracks are counted.
  int look_back_frames = 10;
  int look_ahead_frames = 10;

  // Both in [0, 100000]; otherwise false with a message naming the field.
  bool IsValid(std::string* error) const;
};

// The scorecard of one prepared sequence (sequence.h). For each event, in order:
//  - concerned entities: the listed gt ids that are targets of the sequence (others are left
//    out); for an event without entities, every target with a gt row in first_frame -
//    look_back .. last_frame + look_ahead;
//  - per entity, by the CLEAR matching: before / after (ScorecardOptions), the outcome
//    (IdentityOutcome), the reacquire delay, the event frames present and tracked, its CLEAR id
//    switches in the window first_frame .. last_frame + look_ahead and those in the look-back;
//  - per event: tracker ids whose first row lies in the window, and those of them never matched
//    to any gt id in the whole sequence (false tracks);
// then OutcomeCounts per kind and per parameter bin (AggregateScorecard).
// Throws std::invalid_argument when the options are not valid.
Scorecard ComputeScorecard(const SequenceData& seq, const std::vector<EventRecord>& events,
                           const ScorecardOptions& options = {});

// The same from the files' rows: prepares `input` first (sequence.h; throws as EvaluateSequence).
Scorecard ComputeScorecard(const SequenceInput& input, const std::vector<EventRecord>& events,
                           const ScorecardOptions& options = {});

// Recomputes by_kind and bins from scorecard->events (used after pooling events).
void AggregateScorecard(Scorecard* scorecard);

// Several sequences' scorecards as one: the events pooled in the given order, then aggregated.
// The parts must share look_back_frames and look_ahead_frames (std::invalid_argument otherwise).
Scorecard CombineScorecards(const std::vector<const Scorecard*>& parts);

// The binnings (docs/metrics.md "Bins"): for each kind, the parameter values an event is binned
// by. Numeric values are read from the event's params (zoom_ratio is derived from from_hfov_deg
// and to_hfov_deg, duration_frames is last_frame - first_frame + 1); an event without a value
// (or with one that is not a number) is left out of that binning.
struct Binning {
  EventKind kind;
  std::string param;
  bool categorical = false;
  std::vector<double> edges;  // numeric: bins (-inf, e0), [e0, e1), ..., [e_last, +inf)
};
const std::vector<Binning>& ScorecardBinnings();

// {"look_back_frames", "look_ahead_frames", "events": [...], "by_kind": {KIND: counts},
//  "bins": [...]}; layout in docs/metrics.md. Undefined ratios are null.
nlohmann::json ScorecardToJson(const Scorecard& scorecard);

// Three tables: one row per event and entity, one per kind, one per non-empty bin.
void PrintScorecard(std::ostream& out, const Scorecard& scorecard);

}  // namespace skytrack::eval
