#pragma once
// Value types of the evaluation: per-sequence (or combined) results of each metric family.
// Counts are integers stored as long; ratios are fractions in [0, 1] (MOTA and MODA can be < 0).
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "core/types.h"

namespace skytrack::eval {

// The 19 HOTA localisation thresholds alpha = 0.05, 0.10, ..., 0.95, computed as TrackEval's
// np.arange(0.05, 0.99, 0.05) does (0.05 + a * 0.05 in double arithmetic).
constexpr int kNumAlphas = 19;
std::array<double, kNumAlphas> HotaAlphas();

using AlphaArray = std::array<double, kNumAlphas>;

// HOTA family (Luiten et al., IJCV 2021), TrackEval's hota.py. Arrays are per alpha; the scalar
// accessors are means over the 19 alphas.
struct HotaResult {
  std::array<long, kNumAlphas> tp{}, fn{}, fp{};
  AlphaArray hota{}, det_a{}, ass_a{}, loc_a{}, det_re{}, det_pr{}, ass_re{}, ass_pr{};

  static double Mean(const AlphaArray& a);
  double HOTA() const { return Mean(hota); }
  double DetA() const { return Mean(det_a); }
  double AssA() const { return Mean(ass_a); }
  double LocA() const { return Mean(loc_a); }
  double DetRe() const { return Mean(det_re); }
  double DetPr() const { return Mean(det_pr); }
  double AssRe() const { return Mean(ass_re); }
  double AssPr() const { return Mean(ass_pr); }
};

// CLEAR MOT (Bernardin and Stiefelhagen 2008), TrackEval's clear.py. MOTP is the mean IoU of the
// matched pairs.
struct ClearResult {
  long tp = 0, fn = 0, fp = 0, idsw = 0, frag = 0, mt = 0, pt = 0, ml = 0;
  double motp_sum = 0;  // sum of IoU over matches (combines by summing)
  double mota = 0, motp = 0, moda = 0;
};

// Identity metrics (Ristani et al. 2016), TrackEval's identity.py.
struct IdentityResult {
  long idtp = 0, idfn = 0, idfp = 0;
  double idf1 = 0, idp = 0, idr = 0;
};

// Per-frame credits of one ground-truth track for EAO: phi(k), k = 1..L, for both id rules.
struct EaoCredits {
  std::vector<double> ouid, auid;
};

// Expected average overlap (docs/metrics.md), both id rules. The interval [n_lo, n_hi] is shared.
// curve_*[N - 1] = Phi(N) for N = 1..max L.
struct EaoResult {
  double eao_ouid = 0, eao_auid = 0;
  int n_lo = 0, n_hi = 0;
  std::vector<double> curve_ouid, curve_auid;
};

// Everything computed for one sequence, or for several combined.
struct SequenceMetrics {
  std::string name;
  HotaResult hota;
  ClearResult clear;
  IdentityResult identity;
  std::vector<EaoCredits> eao_credits;  // one per ground-truth id (pooled when combined)
  EaoResult eao;
  long num_frames = 0, num_gt_dets = 0, num_tracker_dets = 0, num_gt_ids = 0, num_tracker_ids = 0;
};

// ---- Per-class scores (docs/metrics.md "Per-class scores") ----

// One class evaluated on its own: the gt rows of that class against the tracker rows of that
// class (TrackEval's class-wise evaluation, as for KITTI).
struct ClassMetrics {
  int class_id = 0;        // MOT17 numbering (1 pedestrian, 2 person on vehicle, 3 car)
  std::string class_name;  // ClassName(class_id)
  SequenceMetrics metrics;
};

// The per-class scores of one sequence (or of several combined), beside the class-agnostic ones.
struct PerClassMetrics {
  // False when no tracker row carries a class (the track file's column 8 is absent or < 1 on
  // every row): then no class is scored and `classes` is empty.
  bool tracks_have_classes = false;
  long unclassified_tracker_rows = 0;  // tracker rows without a class: in no class
  std::vector<ClassMetrics> classes;   // ascending class id
};

// ---- Per-event scorecard (docs/metrics.md "Per-event scorecard") ----

// What became of one entity's identity across one event.
enum class IdentityOutcome {
  kKept,      // matched before and after, to the same track id
  kSwitched,  // matched before and after, to different track ids
  kLost,      // matched before; present after but not matched within the look-ahead
  kNoBefore,  // not matched in the look-back (absent or missed): not judged
  kNoAfter,   // matched before; no gt row within the look-ahead (gone, or the sequence ended)
};
// "kept", "switched", "lost", "no_before", "no_after".
const char* ToString(IdentityOutcome outcome);

// One concerned entity of one event. Frames are 1-based; 0 means "none".
struct EntityOutcome {
  int gt_id = 0;  // as in gt.txt
  IdentityOutcome outcome = IdentityOutcome::kNoBefore;
  int before_frame = 0, before_track = 0;  // last match before first_frame (track id as in the file)
  int after_frame = 0, after_track = 0;    // first match after last_frame
  // after_frame - last_frame - 1 (0: tracked in the first frame after the event); -1: not
  // tracked within the look-ahead.
  int reacquire_delay_frames = -1;
  int event_frames_present = 0, event_frames_tracked = 0;  // gt rows / matched rows in the event
  int id_switches = 0;  // CLEAR id switches of this entity in the window
  // ... and in the look-back (first_frame - look_back .. first_frame - 1): a switch in the run-up
  // to the event, which the outcome (judged from the last match before first_frame) cannot see.
  int id_switches_before = 0;
};

// One event instance with its entities' outcomes. The window is first_frame .. last_frame +
// look-ahead.
struct EventScore {
  EventRecord event;
  int window_first_frame = 0, window_last_frame = 0;
  std::vector<EntityOutcome> entities;
  int new_tracks = 0;        // tracker ids whose first row is in the window
  int new_false_tracks = 0;  // of those, the ones never matched to any gt id
  int id_switches = 0;       // sum over the entities
};

// Counts over a set of events and their entity outcomes.
struct OutcomeCounts {
  long events = 0, entities = 0;
  long kept = 0, switched = 0, lost = 0, no_before = 0, no_after = 0;
  long id_switches = 0, id_switches_before = 0, new_false_tracks = 0;
  long reacquired = 0;             // entities tracked within the look-ahead
  long reacquire_delay_sum = 0;    // sum of their reacquire_delay_frames

  long Judged() const { return kept + switched + lost; }
  // kept / (kept + switched + lost); NaN when nothing was judged.
  double KeptRate() const;
  // Mean reacquire_delay_frames over the reacquired entities; NaN when none.
  double MeanReacquireDelay() const;
};

// The events of one kind whose parameter falls in one bin: numeric bins are [lo, hi) (lo may be
// -inf, hi +inf), categorical ones hold one value.
struct ScorecardBin {
  EventKind kind = EventKind::kDetectionGap;
  std::string param;  // e.g. "duration_frames", "zoom_ratio", "by"
  std::string label;  // "[4, 8)", "< 2", ">= 64", or the categorical value
  bool categorical = false;
  double lo = 0, hi = 0;  // numeric bins only
  OutcomeCounts counts;
};

// The per-event scorecard of one sequence (or of several pooled).
struct Scorecard {
  int look_back_frames = 0, look_ahead_frames = 0;
  std::vector<EventScore> events;                           // in the events file's order
  std::vector<std::pair<EventKind, OutcomeCounts>> by_kind;  // kinds present, enum order
  std::vector<ScorecardBin> bins;                           // non-empty bins, table order
};

}  // namespace skytrack::eval
