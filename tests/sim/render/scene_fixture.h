#pragma once
// Small scenes for the renderer's tests and benchmarks: a look-at camera, people, vehicles,
// trees and boxes placed from scenes/ meshes.
#include <cmath>
#include <string>

#include "geometry/camera.h"
#include "sim/assets/appearance.h"
#include "sim/assets/gait.h"
#include "sim/assets/model.h"
#include "sim/assets/pose.h"
#include "sim/render/render_scene.h"

namespace skytrack::sim::render::testing {

// Camera at p_WC looking at target, image x to the right of the view direction and y down
// (world north up the image when looking straight down).
inline geometry::PinholeCamera LookAt(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& target,
                                      double hfov_deg, int width_px, int height_px) {
  const Eigen::Vector3d z = (target - p_WC).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::fabs(z.dot(up)) > 0.999) up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = z.cross(up).normalized();
  const Eigen::Vector3d y = z.cross(x);
  geometry::CameraPose pose;
  pose.R_WC.col(0) = x;
  pose.R_WC.col(1) = y;
  pose.R_WC.col(2) = z;
  pose.p_WC = p_WC;
  return geometry::PinholeCamera(geometry::Intrinsics::FromHfov(hfov_deg, width_px, height_px), pose);
}

class SceneBuilder {
 public:
  explicit SceneBuilder(std::string scenes_dir) : library_(std::move(scenes_dir)) {}

  assets::MeshLibrary& library() { return library_; }

  // A person at (x, y) on flat ground facing yaw_rad (ccw from east), at gait phase.
  DrawItem Person(uint32_t id, double x, double y, double yaw_rad, const scenario::Appearance& app,
                  assets::Gait gait = assets::Gait::kWalk, double phase_rad = 0.0) {
    assets::ModelHandle m = library_.Get("person.gltf");
    const assets::Look look = assets::PersonLook(*m, app);
    const assets::JointAngles a = assets::GaitAngles(gait, phase_rad);
    DrawItem item;
    item.model = m;
    item.X_WN = assets::PoseNodes(
        *m, assets::PlaceModel(Eigen::Vector3d(x, y, a.bob_m), yaw_rad, look.scale),
        assets::GaitRotations(a));
    item.node_visible = look.node_visible;
    item.material_rgb = look.material_rgb;
    item.entity_id = id;
    return item;
  }

  // Any model placed at (x, y, z) with yaw and per-axis scale, colours from the file.
  DrawItem Place(const std::string& file, uint32_t id, const Eigen::Vector3d& p_W, double yaw_rad,
                 const Eigen::Vector3d& scale = Eigen::Vector3d::Ones()) {
    assets::ModelHandle m = library_.Get(file);
    DrawItem item;
    item.model = m;
    item.X_WN = assets::PoseNodes(*m, assets::PlaceModel(p_W, yaw_rad, scale));
    item.entity_id = id;
    return item;
  }

 private:
  assets::MeshLibrary library_;
};

}  // namespace skytrack::sim::render::testing
