#pragma once
// Re-acquisition (issue 24): a store of lost identities and the step that gives a newly confirmed
// track the id of a target that left the view, hid or went undetected. Its own component
// (library skytrack_tracker_reacquire: core + the option tables, no OpenCV, no libtorch); the
// stage every configuration ends in (reacquire_stage.h) uses it (tracker/README.md,
// "Re-acquisition").
//
// Use, per frame (by the stage):
//   store.Add(LostIdentity)   when a confirmed track ends or its predicted box left the image;
//   store.Forget(now_s)       drops identities absent longer than max_absence_s;
//   store.Match(new_tracks, now_s, scorer)
//                             newly confirmed tracks (hits >= min_hits) against every stored
//                             identity; one-to-one; matched identities leave the store.
//
// Frames of a state: kGround, the target's ground position in metres in a local ENU frame (east,
// north), what the frame metadata and the camera model give even for pixel-EKF configurations;
// kPixel, without metadata, the box centre in pixels. Only states of the same frame kind are
// compared.
//
// Gate (reachability), for an identity I lost at t_I and a candidate N first seen at t_N,
// dt = t_N - t_I (dt <= 0: refused, the two were seen at the same time or it came first):
//   d     = x_N - (x_I + u_I dt)                       (displacement from where I's last velocity
//                                                       u_I would have taken it, m or px; u_I = 0
//                                                       when unknown)
//   e     = x_N - x_I                                  (displacement from where I was last seen)
//   v     = max speed of I's class (m/s: max_speed_vehicle_m_s for the MOT17 vehicle classes 3-6,
//           max_speed_person_m_s for every other class) or max_speed_px_s (kPixel)
//   P     = P_I + P_N + s0^2 I2                        (s0 = min_std_m or min_std_px, a floor)
//   r     = v dt + 3 sqrt(lambda_max(P))               (the reachable disc's radius)
//   in gate  <=>  |e| <= r                             (physical reach, from the last position)
// A walker cannot reappear 300 m away after 5 s (r = 8 * 5 + 3 sigma).
// Kinematic log-likelihood ratio, same target against "any target inside the reachable disc":
//   S     = P + (s dt)^2 I2                            (unknown change of heading and speed: s the
//                                                       class's spread_*_m_s (spread_px_s), the
//                                                       velocity's spread per axis, growing
//                                                       with dt)
//   llr_k = log N(d; 0, S) - log(1 / (pi r^2))
//         = -log(2 pi) - 0.5 log det S - 0.5 d' S^-1 d + log(pi r^2).
// For a long absence (v dt >> sigma) it runs from +1.5 (d = 0) to -3 (|d| = r), and is 0 at
// |d| = 0.55 r: kinematics only says "plausibly where it would be"; appearance has to carry a
// long absence, and a vehicle needs its last velocity (a car at road speed is far from where it
// was last seen, near where its velocity takes it).
// Score of a pair in the gate:
//   score = kinematic_weight * llr_k + appearance_weight * scorer.Llr(N, I)
// (weights 1: independent log-likelihood ratios add). Pairs whose score is <= threshold_llr are
// refused; the rest are assigned one-to-one by maximum total (score - threshold_llr) with the
// optimal linear assignment (core/assignment.h, SolveMaxWeight), so two look-alikes returning
// together are assigned jointly, not first come first served. An assigned pair is then kept only
// when it beats every other pair in the gate of its candidate or of its identity (below the
// threshold too) by at least margin_llr (0: no such check, the assignment alone decides): when
// two look-alikes return together and neither kinematics nor appearance tells them apart, both
// stay new rather than risk a swap.
// Class: the candidate's class must equal the identity's (a mismatch is refused and counted as
// refused_by_class; the track class is its detections' majority, track_class.h).
// Determinism: the store is ordered by id, candidates by key (the matrix's rows and columns); no
// unordered container; the same inputs give the same matches whatever the order of the candidate
// vector or of the Adds. Exact ties of the total are broken by the solver's fixed rule on that
// id-ordered matrix (core/assignment.h).
#include <map>
#include <string>
#include <vector>

#include "tracker/options.h"

namespace skytrack::tracker {

struct ReacquireOptions {
  // The stage runs (reacquire_stage.h); false: the associator's tracks as they are.
  bool enabled = true;
  // The calibration of the appearance log-likelihood ratio, the threshold and the margin, per
  // visual part (`skytrack calibrate-reacquire`; docs/trackers.md "Re-acquisition"). "": the
  // shipped one, reacquire-calibration.json of the source tree's models/ (whatever --models says).
  std::string calibration;
  // Added to the calibration's threshold (a user's trade-off between false and missed
  // re-acquisitions; 0: the calibrated one).
  double threshold_shift = 0.0;
  // Cut a track where two consecutive detections lie farther apart on the ground than its class
  // can move (reacquire_stage.h): the associator jumped to another target or to clutter.
  bool split_jumps = true;
  // The end of a lost track used to estimate its last velocity (least squares over its
  // detections of the last fit_window_s seconds).
  double fit_window_s = 2.0;
  // Identities absent longer than this are forgotten (Forget, and Match before it matches).
  double max_absence_s = 60.0;
  // Identities held at most; when full, the one seen longest ago goes first (ties: smaller id).
  int capacity = 256;
  // Appearance features kept per identity (the most recent); the SSD comparator's gallery is 5.
  int gallery_size = 5;
  // A new track may claim an identity only after this many detections (one false alarm cannot
  // steal an identity); the MHT's and greedy's confirmation is 3 as well.
  int min_hits = 3;
  // Plausible top speeds, m/s. Persons (every non-vehicle MOT17 class): a runner's pace, 8 m/s
  // as the project's own two_runners_road runs (a walker does 1-1.5 m/s; a sprint is ~10 m/s,
  // not held for seconds). Vehicles (MOT17 classes 3-6): 40 m/s (144 km/h, above road speed).
  double max_speed_person_m_s = 8.0;
  double max_speed_vehicle_m_s = 40.0;
  // Without metadata (kPixel): apparent speed bound in pixels per second for every class. Camera
  // motion dominates there (a slew moves everything); 100 px/s lets a target come back within
  // ~500-1000 px after 5-10 s, and appearance has to decide the rest.
  double max_speed_px_s = 100.0;
  // Spread of the velocity change over an absence, per axis (m/s, or px/s without metadata):
  // the predicted position's uncertainty grows as spread * dt. A third of the top speed would
  // be "any heading"; walkers and cars mostly keep going, and the calibration data say how much
  // (docs/trackers.md "Re-acquisition").
  double spread_person_m_s = 8.0 / 3.0;
  double spread_vehicle_m_s = 40.0 / 3.0;
  double spread_px_s = 100.0 / 3.0;
  // Floors of the position spread (per axis): a ground fix is metre-level at the usual slant
  // ranges; a box centre a few pixels.
  double min_std_m = 1.0;
  double min_std_px = 4.0;
  // A pair's score must exceed this (log-likelihood ratio). Not a part option: the stage sets it
  // to the calibration's threshold for its appearance plus threshold_shift (0 here: the Bayes
  // decision at equal prior odds and equal costs, what IdentityStore alone uses).
  double threshold_llr = 0.0;
  // A match must beat every other explanation in the gate (another identity for its candidate,
  // another candidate for its identity) by this much (llr); look-alikes that kinematics cannot
  // tell apart are left unmatched rather than swapped. Not a part option: the calibration's
  // margin_llr (0 here).
  double margin_llr = 0.0;
  double kinematic_weight = 1.0;
  double appearance_weight = 1.0;

  // Whether every option keeps its rule in ReacquireOptionTable() and threshold_llr is finite;
  // otherwise false and *error (when not null) is "KEY: VALUE: RULE" of the first that does not.
  bool IsValid(std::string* error) const;
};

// The options of the "reacquire" part: what --set, a tracker file and IsValid check.
const OptionTable<ReacquireOptions>& ReacquireOptionTable();

// True for the MOT17 vehicle classes (3 car, 4 bicycle, 5 motorbike, 6 non-motorised vehicle):
// the same classes as geo_ekf.h's IsVehicleClass (a test holds them equal), repeated here so this
// library does not link the comparators (OpenCV).
bool ReacquireIsVehicleClass(int class_id);

enum class ReacquireFrame { kGround, kPixel };

// A position and its 2x2 covariance (symmetric: cov_xy once) in one frame kind: kGround metres
// (x east, y north in the local ENU frame), kPixel pixels (x right, y down; the box centre).
// A lost identity's last velocity (m/s or px/s; 0 when unknown) predicts where it would be; a
// new track's is not read.
struct ReacquireState {
  ReacquireFrame frame = ReacquireFrame::kGround;
  double x = 0, y = 0;
  double cov_xx = 1, cov_xy = 0, cov_yy = 1;
  double vx = 0, vy = 0;
};

// One appearance feature: a Siamese embedding or an SSD chip (its values as floats).
struct AppearanceFeature {
  enum class Kind { kEmbedding, kChip };
  Kind kind = Kind::kEmbedding;
  std::vector<float> values;
};

// What is kept of a confirmed track that ended or left the image.
struct LostIdentity {
  int id = 0;                // the output id it keeps
  int class_id = -1;         // MOT17 numbering (the track's class, track_class.h)
  double last_seen_s = 0;    // time of its last detection, seconds
  int last_seen_frame = 0;
  // The track's last output row (>= last_seen_frame: a predicted box may follow); a candidate
  // whose first_seen_frame is not after it is refused by the gate (0: unknown, not checked).
  int last_row_frame = 0;
  ReacquireState state;      // where it was last seen
  std::vector<AppearanceFeature> gallery;  // oldest first; Add keeps the last gallery_size
};

// A newly confirmed track that may claim a stored identity.
struct NewTrack {
  long key = 0;              // the associator's handle (unique within one Match call)
  int class_id = -1;
  double first_seen_s = 0;   // time of its first detection, seconds
  int first_seen_frame = 0;
  ReacquireState state;      // where it was first seen (same frame kind as the identities)
  std::vector<AppearanceFeature> features;
  int hits = 0;              // detections so far
};

// Appearance evidence: log-likelihood ratio that the new track and the identity are the same
// target (the configuration's visual comparator implements it when this is wired in).
class AppearanceScorer {
 public:
  virtual ~AppearanceScorer() = default;
  virtual double Llr(const NewTrack& track, const LostIdentity& identity) const = 0;
};

// No appearance evidence (kinematics only).
class NullAppearanceScorer final : public AppearanceScorer {
 public:
  double Llr(const NewTrack&, const LostIdentity&) const override { return 0.0; }
};

// One accepted match: the track `track_key` takes identity `id`.
struct ReacquireMatch {
  long track_key = 0;
  int id = 0;
  double score = 0;          // weighted total (what was compared with threshold_llr)
  double kinematic_llr = 0;  // llr_k, unweighted
  double appearance_llr = 0; // scorer.Llr, unweighted
};

// Kinematic gate and log-likelihood ratio of one pair (the formulas above); false when the frame
// kinds differ, dt <= 0 or |d| > r. Exposed for tests and for the wiring's diagnostics.
bool ReacquireKinematics(const ReacquireOptions& options, const LostIdentity& identity,
                         const NewTrack& track, double* llr);

class IdentityStore {
 public:
  // Throws std::invalid_argument when the options are invalid.
  explicit IdentityStore(const ReacquireOptions& options = {});

  // Stores `identity` (replacing a stored one of the same id), its gallery cut to the last
  // gallery_size features; when the store is then over capacity, the identity seen longest ago
  // (smallest last_seen_s, then smallest id) is forgotten. Throws std::invalid_argument for a
  // non-finite time, position or covariance, or a covariance that is not positive semi-definite.
  void Add(LostIdentity identity);
  // Forgets every identity with now_s - last_seen_s > max_absence_s.
  void Forget(double now_s);
  // Forget(now_s), then matches the candidates with hits >= min_hits one-to-one to the stored
  // identities (gate, class, score above threshold_llr, maximum total); the matched identities
  // leave the store. Result sorted by track key. Throws std::invalid_argument for two candidates
  // with the same key.
  std::vector<ReacquireMatch> Match(const std::vector<NewTrack>& tracks, double now_s,
                                    const AppearanceScorer& scorer);

  size_t size() const { return identities_.size(); }
  bool Contains(int id) const { return identities_.count(id) > 0; }
  const std::map<int, LostIdentity>& identities() const { return identities_; }
  const ReacquireOptions& options() const { return options_; }

  // Counters (tracker/README.md "Counters"), over the store's lifetime:
  //   reacquire_stored                 identities added
  //   reacquire_stored_now             identities held now
  //   reacquire_matched                identities re-acquired (matches returned)
  //   reacquire_forgotten_by_age       dropped by max_absence_s
  //   reacquire_forgotten_by_capacity  dropped because the store was full
  //   reacquire_candidates_too_young   candidates passed with hits < min_hits (not compared)
  //   reacquire_refused_by_class       (candidate, identity) pairs of different classes
  //   reacquire_refused_by_gate        pairs of one class outside the reachability gate (frame
  //                                    kinds differ, dt <= 0, or |d| > r)
  //   reacquire_refused_by_threshold   pairs in the gate whose score is <= threshold_llr
//   reacquire_refused_by_ambiguity   assigned pairs refused because another pair in the gate of
//                                    the same candidate or identity scored within margin_llr
  std::map<std::string, double> Stats() const;

 private:
  ReacquireOptions options_;
  std::map<int, LostIdentity> identities_;  // by id
  long stored_ = 0, matched_ = 0, forgotten_by_age_ = 0, forgotten_by_capacity_ = 0;
  long too_young_ = 0, refused_by_class_ = 0, refused_by_gate_ = 0, refused_by_threshold_ = 0;
  long refused_by_ambiguity_ = 0;
};

}  // namespace skytrack::tracker
