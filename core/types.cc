#include "core/types.h"

#include <algorithm>
#include <cstring>
#include <tuple>

namespace skytrack {

double IoU(const BoundingBox& a, const BoundingBox& b) {
  const double ix = std::max(0.0, std::min(a.x_px + a.w_px, b.x_px + b.w_px) - std::max(a.x_px, b.x_px));
  const double iy = std::max(0.0, std::min(a.y_px + a.h_px, b.y_px + b.h_px) - std::max(a.y_px, b.y_px));
  const double inter = ix * iy;
  const double uni = a.area_px2() + b.area_px2() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

namespace {
constexpr const char* kEventKindNames[] = {
    "detection_gap", "illumination", "motion_blur", "sensor_noise", "zoom", "gimbal_slew",
    "occlusion", "out_of_view", "overlap", "stop", "platform_turn"};
}  // namespace

const char* ToString(EventKind kind) { return kEventKindNames[static_cast<int>(kind)]; }

bool FromString(const std::string& name, EventKind* out) {
  for (size_t i = 0; i < sizeof kEventKindNames / sizeof kEventKindNames[0]; ++i)
    if (name == kEventKindNames[i]) {
      *out = static_cast<EventKind>(i);
      return true;
    }
  return false;
}

bool EventRecordLess(const EventRecord& a, const EventRecord& b) {
  const int kind = std::strcmp(ToString(a.kind), ToString(b.kind));
  if (a.first_frame != b.first_frame) return a.first_frame < b.first_frame;
  if (kind != 0) return kind < 0;
  return std::tie(a.entities, a.last_frame, a.params) < std::tie(b.entities, b.last_frame, b.params);
}

}  // namespace skytrack
