#include "core/types.h"

#include <algorithm>

namespace skytrack {

double IoU(const BoundingBox& a, const BoundingBox& b) {
  const double ix = std::max(0.0, std::min(a.x_px + a.w_px, b.x_px + b.w_px) - std::max(a.x_px, b.x_px));
  const double iy = std::max(0.0, std::min(a.y_px + a.h_px, b.y_px + b.h_px) - std::max(a.y_px, b.y_px));
  const double inter = ix * iy;
  const double uni = a.area_px2() + b.area_px2() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

}  // namespace skytrack
