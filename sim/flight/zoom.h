#pragma once
// Zoom schedule: horizontal field of view over time, from scenario::CameraSpec.
//
// The schedule's keyframes are (0, camera.hfov_deg) followed by camera.zoom (a zoom keyframe at
// t_s <= 0 replaces the implicit first one). Before the first keyframe and after the last the
// value is held. Between keyframes k and k+1:
//   smooth:  hfov = h_k + (h_{k+1} - h_k) (1 - cos(pi s)) / 2,  s = (t - t_k) / (t_{k+1} - t_k)
//            (cosine ease: zero zoom rate at every keyframe);
//   stepped: hfov = h_k (held until the next keyframe, which then applies at once).
// So a late zoom-in is written as two keyframes: {t: 14, hfov: 30} then {t: 16, hfov: 10}.
#include <vector>

#include "scenario/scenario.h"

namespace skytrack::sim::flight {

class ZoomSchedule final {
 public:
  // Throws std::invalid_argument on an hfov outside (0, 180) or times that do not increase.
  explicit ZoomSchedule(const scenario::CameraSpec& camera);

  double HfovDeg(double t_s) const;
  const std::vector<scenario::ZoomKeyframe>& keyframes() const { return keys_; }

 private:
  std::vector<scenario::ZoomKeyframe> keys_;
  scenario::ZoomInterpolation interpolation_;
};

}  // namespace skytrack::sim::flight
