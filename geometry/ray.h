#pragma once
// Ray intersections with the ground: a horizontal plane, or a terrain height field z = h(e, n).
#include <functional>
#include <optional>

#include <Eigen/Core>

namespace skytrack::geometry {

// Height of the terrain above the ENU origin at (east_m, north_m).
using TerrainHeightFn = std::function<double(double east_m, double north_m)>;

// First intersection of the ray origin + s*dir (s > 0) with the plane z = height_m; nullopt
// when the ray is parallel to or points away from the plane.
std::optional<Eigen::Vector3d> IntersectHorizontalPlane(const Eigen::Vector3d& origin_W,
                                                        const Eigen::Vector3d& dir_W,
                                                        double height_m = 0);

// First intersection of a ray with a height field: marches in steps of step_m (along the ray)
// until the ray is below the terrain, then bisects to tolerance_m. nullopt when the ray stays
// above the terrain for max_range_m. Starts above the terrain is assumed; if the origin is
// below it the origin itself is returned.
std::optional<Eigen::Vector3d> IntersectTerrain(const Eigen::Vector3d& origin_W,
                                                const Eigen::Vector3d& dir_W,
                                                const TerrainHeightFn& height,
                                                double max_range_m = 50000, double step_m = 1.0,
                                                double tolerance_m = 1e-6);

}  // namespace skytrack::geometry
