#pragma once
// The appearance a configuration's visual comparator lends to re-acquisition (reacquire_stage.h):
// one feature per detection of a frame, and the distance between two sets of features (the
// comparator's own gallery rule: the smallest over pairs). The stage turns the distance into a
// log-likelihood ratio with the calibration map of this appearance's name
// (models/reacquire-calibration.json, `skytrack calibrate-reacquire`, docs/trackers.md
// "Re-acquisition").
// Implemented by the SSD comparator (its chip, shrunk to kReacquireChipPx square and normalised
// again) and the Siamese comparators (the embedding of the frame's batch).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tracker/observation.h"
#include "tracker/reacquire.h"

namespace skytrack::tracker {

class ReacquireAppearance {
 public:
  virtual ~ReacquireAppearance() = default;
  // The key of its calibration map: the visual part's name ("ssd", "siamese", "siamese-attn").
  virtual std::string appearance_name() const = 0;
  // (*features)[i] for frame.observations[i]; empty values for a detection without a chip. Called
  // after the associator processed the frame, so a per-frame cache of it may be read; the result
  // must not depend on the cache.
  virtual void Describe(const FrameInput& frame, std::vector<AppearanceFeature>* features) const = 0;
  // The smallest distance over the pairs of features of a and b (features with empty values are
  // skipped); false when either side has none.
  virtual bool Distance(const std::vector<AppearanceFeature>& a,
                        const std::vector<AppearanceFeature>& b, double* distance) const = 0;
};

// The smallest distance(x, y, n) over the pairs of features of a and b of equal, non-zero length
// (the gallery rule of both visual comparators' Distance); false when there is no such pair.
template <class PairDistance>
bool SmallestPairDistance(const std::vector<AppearanceFeature>& a,
                          const std::vector<AppearanceFeature>& b, PairDistance distance,
                          double* smallest) {
  double best = std::numeric_limits<double>::infinity();
  for (const AppearanceFeature& x : a) {
    if (x.values.empty()) continue;
    for (const AppearanceFeature& y : b)
      if (y.values.size() == x.values.size())
        best = std::min(best, double(distance(x.values.data(), y.values.data(), x.values.size())));
  }
  if (!std::isfinite(best)) return false;
  *smallest = best;
  return true;
}

// Side of the SSD comparator's re-acquisition chip (its 100x100 chip shrunk by area averaging):
// 20x20x3 values, 4.8 kB a detection, enough for the colour layout SSD compares.
inline constexpr int kReacquireChipPx = 20;

}  // namespace skytrack::tracker
