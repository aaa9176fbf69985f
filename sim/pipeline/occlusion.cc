#include "sim/pipeline/occlusion.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <utility>

namespace skytrack::sim::pipeline {
namespace {

// A terrain hit this close to the sample is the ground the entity stands on.
constexpr double kOwnGround_m = 0.5;

}  // namespace

std::vector<Eigen::Vector3d> BodySamples_W(const world::WorldModel& world,
                                           const world::WorldState& state, int index,
                                           const Eigen::Vector3d& p_WC) {
  const world::EntityModel& em = world.entities()[size_t(index)];
  const world::EntityState& es = state.entities[size_t(index)];
  std::vector<Eigen::Vector3d> out;
  if (em.body.capsule) {
    // Across the horizontal line of sight (any horizontal direction when looking straight down).
    Eigen::Vector2d los = (es.p_W - p_WC).head<2>();
    Eigen::Vector2d across(1, 0);
    if (los.norm() > 1e-9) across = Eigen::Vector2d(-los.y(), los.x()).normalized();
    for (int h = 0; h < 5; ++h)
      for (int a = -1; a <= 1; ++a) {
        const double z = (0.1 + 0.2 * h) * em.body.height_m;
        const double off = 0.6 * em.body.radius_m * a;
        out.push_back(es.p_W + Eigen::Vector3d(off * across.x(), off * across.y(), z));
      }
  } else {
    const double c = std::cos(es.yaw_rad), s = std::sin(es.yaw_rad);
    const Eigen::Vector3d centre = es.p_W + Eigen::Vector3d(0, 0, 0.5 * em.body.size_m.z());
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k) {
          const double x = em.body.size_m.x() * i / 3.0, y = em.body.size_m.y() * j / 3.0;
          out.push_back(centre + Eigen::Vector3d(c * x - s * y, s * x + c * y,
                                                 em.body.size_m.z() * k / 3.0));
        }
  }
  return out;
}

std::vector<OcclusionCause> FindOcclusionCauses(const world::WorldModel& world,
                                                const world::WorldState& state,
                                                const geometry::PinholeCamera& camera, int index) {
  const Eigen::Vector3d& p_WC = camera.pose().p_WC;
  const auto& K = camera.intrinsics();
  std::vector<Eigen::Vector3d> in_image;
  for (const Eigen::Vector3d& p : BodySamples_W(world, state, index, p_WC)) {
    Eigen::Vector2d uv;
    if (camera.Project(p, &uv) && uv.x() >= 0 && uv.x() < K.width_px && uv.y() >= 0 &&
        uv.y() < K.height_px)
      in_image.push_back(p);
  }
  // Blocked samples by blocker, keyed (kind, index) so ties break terrain, occluders, entities.
  std::map<std::pair<int, int>, int> blocked;
  int total = 0;
  const auto hits = world.FirstHits(state, p_WC, in_image, index);
  for (size_t i = 0; i < hits.size(); ++i) {
    if (!hits[i]) continue;
    const double to_sample_m = (in_image[i] - p_WC).norm();
    if (hits[i]->kind == world::RayHit::Kind::kTerrain &&
        hits[i]->distance_m > to_sample_m - kOwnGround_m)
      continue;
    ++blocked[{int(hits[i]->kind), hits[i]->index}];
    ++total;
  }
  std::vector<OcclusionCause> out;
  for (const auto& [key, n] : blocked) {
    OcclusionCause c;
    c.by = key.first == int(world::RayHit::Kind::kTerrain)    ? OcclusionCause::By::kTerrain
           : key.first == int(world::RayHit::Kind::kOccluder) ? OcclusionCause::By::kOccluder
                                                               : OcclusionCause::By::kEntity;
    c.index = key.second;
    c.share = double(n) / double(total);
    out.push_back(c);
  }
  // Largest share first; equal shares keep the map's order.
  std::stable_sort(out.begin(), out.end(),
                   [](const OcclusionCause& a, const OcclusionCause& b) { return a.share > b.share; });
  return out;
}

}  // namespace skytrack::sim::pipeline
