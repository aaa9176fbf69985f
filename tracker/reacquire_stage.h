#pragma once
// Re-acquisition as a stage after the associator (issue 24; docs/trackers.md "Re-acquisition"):
// one wrapper around any Associator (greedy or MHT), so every configuration gets it through the
// "reacquire" part. The associator runs unchanged; the stage records, per frame, each detection's
// ground position (its foot pixel through the frame's metadata camera, whatever the kinematic
// comparator) and its appearance feature (the configuration's visual comparator,
// reacquire_appearance.h), and at Finish replays the associator's tracks in time order through an
// IdentityStore (reacquire.h):
//   - (with split_jumps, first: a track is cut where two of its consecutive detections lie farther
//     apart on the ground than its class can move in the time between them, v dt + 3 sigma with
//     sigma from both ground spreads, floored at min_std_m: the associator's track jumped to
//     another target or to clutter; each piece after a cut is a track of its own, with a new id
//     above every id of the output, so a piece that is the target again can re-acquire the
//     first's id)
//   - (a track of fewer than min_hits detections neither claims nor leaves an identity)
//   - a track's identity enters the store after its last detection (the frame after it), with
//     its class (majority of its detections, track_class.h's rule), its last state (position at
//     its last detection and velocity fitted over its last fit_window_s, on the ground; in pixels
//     when its last detection has no ground position: no metadata, no frame centre), its last
//     gallery_size appearance features, and when it was last seen;
//   - a track is a candidate once it has min_hits detections (on the frame of its min_hits-th):
//     its class and state from those first detections, their features; the frame's candidates are
//     matched one-to-one to the stored identities (IdentityStore::Match);
//   - a matched track takes the identity's id on every row, from its first frame on; its own
//     identity, when it ends, is stored under that id again (a target can be re-acquired many
//     times).
// Nothing is added: the rows are the associator's (boxes, confidences, frames), only ids change;
// a re-acquired id never shows twice on one frame (a candidate must start after the identity's
// last row). The replay is causal: a decision at frame f uses only rows up to f of the
// associator's output (whose own N-scan decisions are final there).
// Appearance llr (CalibratedAppearanceScorer): clamp(a + b * distance, +-max_abs_llr) with (a, b)
// the calibration map of the visual part's appearance name; a pair where either side has no
// feature (no images) is judged by kinematics against the "none" map's threshold (its appearance
// llr is set to (threshold - threshold_none) / appearance_weight). The store's threshold is the
// map's threshold_llr + reacquire.threshold_shift, its margin the map's margin_llr.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/types.h"
#include "geometry/geodesy.h"
#include "tracker/associator.h"
#include "tracker/observation.h"
#include "tracker/reacquire.h"
#include "tracker/reacquire_appearance.h"

namespace skytrack::tracker {

// The calibration file (models/reacquire-calibration.json, written by `skytrack calibrate-reacquire`,
// docs/trackers.md "Re-acquisition"): per appearance name ("none", "ssd", "siamese",
// "siamese-attn") the appearance map and the threshold.
struct ReacquireCalibrationMap {
  double a = 0, b = 0;          // llr = a + b * distance (b < 0); both 0 for "none"
  double max_abs_llr = 10;
  double threshold_llr = 0;     // of the total score (kinematic + appearance llr)
  double margin_llr = 0;        // ReacquireOptions::margin_llr
};
struct ReacquireCalibration {
  std::string path;
  std::map<std::string, ReacquireCalibrationMap> maps;
};
// Reads and checks the file: InputError naming the file and the field (missing, not JSON, a map
// without finite numbers, b > 0, no "none" map).
ReacquireCalibration ReadReacquireCalibration(const std::string& path);
// The map of `name`; InputError naming the file when it has none (the calibration was made
// without that visual part).
const ReacquireCalibrationMap& CalibrationMapFor(const ReacquireCalibration& calibration,
                                                 const std::string& name);

// The ground position (east, north, metres, in the local ENU frame anchored at the first frame
// centre seen) of a box's foot pixel through a frame's metadata camera, on the horizontal plane
// at the frame centre's height. False without a frame centre or when the ray misses the ground.
class FootProjector {
 public:
  // `anchor`: the local frame's origin; when absent the first frame centre Project sees.
  explicit FootProjector(std::optional<geometry::Geodetic> anchor = std::nullopt);
  // `std_m`, when not null: the spread of that ground point (m) for a foot-pixel error of
  // 1 px + 5 % of the box height (the EKFs' default measurement noise), the larger of the
  // displacements of the point when the foot pixel moves by it across and along the image.
  bool Project(const BoundingBox& box, const FrameMetadata& md, int width_px, int height_px,
               Eigen::Vector2d* east_north_m, double* std_m = nullptr);

 private:
  std::optional<geometry::LocalFrame> local_;
};

// One detection of a track as the stage (and its calibration) sees it.
struct ReacquireSample {
  int frame = 0;
  double t_s = 0;
  int class_id = -1;
  BoundingBox box;
  bool on_ground = false;
  double east_m = 0, north_m = 0;     // when on_ground
  double ground_std_m = 0;            // when on_ground (FootProjector::Project)
  const AppearanceFeature* feature = nullptr;  // null or empty values: none
};

// A detection of a frame as a sample (frame, time, class, box; its ground position when `frame`
// has metadata and the projector places its foot pixel); no feature.
ReacquireSample SampleOf(const Detection& detection, const FrameContext& frame,
                         FootProjector* projector);

// The identity a track leaves when it ends (`samples` its detections in frame order, at least
// one): class by majority (ties: the smaller class), state at its last sample (ReacquireState of
// the frame kind of the last sample; velocity and spread by least squares over the samples of
// its last fit_window_s of that kind, spread floored by the gate), the features of its last
// gallery_size samples. last_seen_* from the last sample; last_row_frame (>= it) the track's last
// output row.
LostIdentity LostIdentityOf(int id, const std::vector<ReacquireSample>& samples,
                            const ReacquireOptions& options);
// A candidate from a track's first min_hits samples (or all, when fewer): class by majority,
// state at its first sample (no velocity), their features.
NewTrack NewTrackOf(long key, const std::vector<ReacquireSample>& samples,
                    const ReacquireOptions& options);

// The appearance llr of the stage (header comment).
class CalibratedAppearanceScorer final : public AppearanceScorer {
 public:
  // `appearance` may be null (no visual part: every pair by kinematics, llr 0).
  CalibratedAppearanceScorer(const ReacquireAppearance* appearance, ReacquireCalibrationMap map,
                             double no_feature_llr);
  double Llr(const NewTrack& track, const LostIdentity& identity) const override;
  // The calibrated llr of a distance.
  double LlrOfDistance(double distance) const;

 private:
  const ReacquireAppearance* appearance_;
  ReacquireCalibrationMap map_;
  double no_feature_llr_;
};

// What the stage needs to know of the configuration.
struct ReacquireStageSetup {
  ReacquireOptions options;              // enabled is not read here
  ReacquireCalibration calibration;
  const ReacquireAppearance* appearance = nullptr;  // the visual comparator's; null: none
  std::optional<geometry::Geodetic> anchor;         // the first metadata row's frame centre
};

// The wrapper (header comment). `setup.appearance` must outlive it (the inner associator owns the
// comparator). Stats(): the inner associator's, the store's reacquire_* counters and
// "reacquire_threshold_llr" (the threshold used), "reacquire_tracks_relabelled" (tracks that took
// a stored id), "reacquire_rows_relabelled" (rows whose id changed), "reacquire_tracks_split"
// (tracks cut by split_jumps), "reacquire_rows_unmatched" (output rows of a track that match none
// of the frame's detections: predicted boxes, not samples),
// "reacquire_invalid_states" (a lost state that was not finite: not stored, counted). InputError
// when the
// calibration has no map for the appearance.
std::unique_ptr<Associator> MakeReacquiringAssociator(std::unique_ptr<Associator> inner,
                                                      ReacquireStageSetup setup);

}  // namespace skytrack::tracker
