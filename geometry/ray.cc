#include "geometry/ray.h"

#include <cmath>

namespace skytrack::geometry {

std::optional<Eigen::Vector3d> IntersectHorizontalPlane(const Eigen::Vector3d& origin_W,
                                                        const Eigen::Vector3d& dir_W,
                                                        double height_m) {
  if (std::abs(dir_W.z()) < 1e-15) return std::nullopt;
  const double s = (height_m - origin_W.z()) / dir_W.z();
  if (!(s > 0)) return std::nullopt;
  Eigen::Vector3d p = origin_W + s * dir_W;
  p.z() = height_m;  // exact on the plane
  return p;
}

std::optional<Eigen::Vector3d> IntersectTerrain(const Eigen::Vector3d& origin_W,
                                                const Eigen::Vector3d& dir_W,
                                                const TerrainHeightFn& height,
                                                double max_range_m, double step_m,
                                                double tolerance_m) {
  const Eigen::Vector3d d = dir_W.normalized();
  // Signed height of the ray point above the terrain at distance s.
  auto clearance = [&](double s) {
    const Eigen::Vector3d p = origin_W + s * d;
    return p.z() - height(p.x(), p.y());
  };
  if (clearance(0) <= 0) return origin_W;
  // March until the ray dips below the terrain.
  double s_lo = 0, s_hi = -1;
  for (double s = step_m; s <= max_range_m + step_m; s += step_m) {
    if (clearance(s) <= 0) {
      s_hi = s;
      break;
    }
    s_lo = s;
  }
  if (s_hi < 0) return std::nullopt;
  // Bisect the bracket [s_lo, s_hi].
  while (s_hi - s_lo > tolerance_m) {
    const double mid = 0.5 * (s_lo + s_hi);
    if (clearance(mid) > 0)
      s_lo = mid;
    else
      s_hi = mid;
  }
  const double s = 0.5 * (s_lo + s_hi);
  return origin_W + s * d;
}

}  // namespace skytrack::geometry
