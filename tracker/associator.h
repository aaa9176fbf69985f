#pragma once
// The Associator (paper Figure 1): links detections across frames into tracks.
// Implementations: greedy (tracker/greedy) and track-oriented MHT (tracker/mht).
#include <map>
#include <string>
#include <vector>

#include "core/types.h"
#include "tracker/observation.h"

namespace skytrack::tracker {

class Associator {
 public:
  virtual ~Associator() = default;
  // The associator and its comparator, joined with '-': "greedy-" or "mht-" + the comparator's
  // name (a fuser's: its children's, "ekf-ssd"), so that it equals the name of the configuration
  // that built it (e.g. "mht-geoekf-ssd"; without metadata that configuration runs, and names,
  // "mht-ekf-ssd").
  virtual std::string name() const = 0;
  // Consume one frame (frames arrive in increasing order; frames without detections too).
  virtual void ProcessFrame(const FrameInput& frame) = 0;
  // End of sequence: every output row (MOTChallenge tracker rows), sorted by frame then id.
  // Delayed decisions (N-scan) are resolved here.
  virtual std::vector<TrackBox> Finish() = 0;
  // The confirmed tracks as known after the last ProcessFrame, without any later decision (what
  // the aircraft knows at that frame: the closed loop's controller reads it, control/): one row
  // per confirmed track alive on that frame, with the frame's number, the track's id (the
  // associator's own, stable across frames; Finish may renumber, and re-acquisition relabels
  // only at Finish), the box of the detection it took on that frame, or, while it coasts on a
  // miss, its predicted box with confidence 0 (no row when the comparator predicts none), and
  // the class of its latest detection. Sorted by id. Calling it changes nothing.
  virtual std::vector<TrackBox> ConfirmedTracks() const = 0;
  // Counters to report (e.g. "hypotheses_mean", "mwis_fallbacks", "compare_calls"), stable names.
  virtual std::map<std::string, double> Stats() const = 0;
};

}  // namespace skytrack::tracker
