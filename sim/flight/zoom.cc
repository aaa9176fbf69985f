#include "sim/flight/zoom.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skytrack::sim::flight {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

ZoomSchedule::ZoomSchedule(const scenario::CameraSpec& camera)
    : interpolation_(camera.interpolation) {
  keys_.push_back({0.0, camera.hfov_deg});
  for (const auto& k : camera.zoom) {
    if (k.t_s <= 0)
      keys_.front() = {0.0, k.hfov_deg};  // replaces the implicit keyframe at t = 0
    else
      keys_.push_back(k);
  }
  for (size_t i = 0; i < keys_.size(); ++i) {
    if (!(keys_[i].hfov_deg > 0 && keys_[i].hfov_deg < 180))
      throw std::invalid_argument("zoom: hfov_deg " + std::to_string(keys_[i].hfov_deg) +
                                  " must be in (0, 180)");
    if (i > 0 && !(keys_[i].t_s > keys_[i - 1].t_s))
      throw std::invalid_argument("zoom: keyframe times must increase (t_s " +
                                  std::to_string(keys_[i].t_s) + ")");
  }
}

double ZoomSchedule::HfovDeg(double t_s) const {
  if (t_s <= keys_.front().t_s) return keys_.front().hfov_deg;
  if (t_s >= keys_.back().t_s) return keys_.back().hfov_deg;
  const auto hi = std::upper_bound(keys_.begin(), keys_.end(), t_s,
                                   [](double t, const scenario::ZoomKeyframe& k) { return t < k.t_s; });
  const auto lo = hi - 1;
  if (interpolation_ == scenario::ZoomInterpolation::kStepped) return lo->hfov_deg;
  const double s = (t_s - lo->t_s) / (hi->t_s - lo->t_s);
  return lo->hfov_deg + (hi->hfov_deg - lo->hfov_deg) * 0.5 * (1.0 - std::cos(kPi * s));
}

}  // namespace skytrack::sim::flight
