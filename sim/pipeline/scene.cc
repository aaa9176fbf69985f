#include "sim/pipeline/scene.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "scenario/load.h"
#include "sim/assets/gait.h"
#include "sim/assets/pose.h"

namespace skytrack::sim::pipeline {
namespace {

render::Rgb ToRgb(const scenario::Colour& c) { return {float(c[0]), float(c[1]), float(c[2])}; }

render::GroundTexture TextureOf(const std::string& name) {
  auto t = render::ParseGroundTexture(name);
  return t ? *t : render::GroundTexture::kNone;
}

// Loads one mesh, turning a load failure into an error that also says who uses the file.
assets::ModelHandle Load(const scenario::Scenario& sc, assets::MeshLibrary* library,
                         const std::string& mesh, const std::string& user) {
  const std::string path = scenario::ResolveAssetPath(sc, mesh);
  try {
    return library->Get(path);
  } catch (const InputError& e) {
    throw InputError(sc.source_file.empty() ? path : sc.source_file,
                     user + ": mesh '" + mesh + "': cannot load " + path + " (" + e.what() + ")");
  }
}

}  // namespace

Eigen::Vector3d SunDirection_W(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * M_PI / 180.0, el = elevation_deg * M_PI / 180.0;
  return Eigen::Vector3d(std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el));
}

SceneContent MakeSceneContent(const scenario::Scenario& sc, const world::WorldModel& world,
                              assets::MeshLibrary* library) {
  SceneContent c;
  // Terrain: the same samples the world collides with.
  const world::TerrainGrid& g = world.terrain();
  if (sc.terrain.kind == scenario::TerrainKind::kFlat) {
    c.terrain = render::Terrain::Flat(sc.terrain.size_m[0], sc.terrain.size_m[1],
                                      ToRgb(sc.terrain.colour), TextureOf(sc.terrain.texture));
  } else {
    c.terrain.x0_m = g.east0_m;
    c.terrain.y0_m = g.north0_m;
    c.terrain.spacing_x_m = c.terrain.spacing_y_m = g.spacing_m;
    c.terrain.nx = g.nx;
    c.terrain.ny = g.ny;
    c.terrain.heights_m = g.heights_m;
    c.terrain.colour = ToRgb(sc.terrain.colour);
    c.terrain.texture = TextureOf(sc.terrain.texture);
  }
  for (const auto& r : sc.roads) {
    render::Road road;
    for (const auto& p : r.points_m) road.centre_m.push_back({p[0], p[1]});
    road.width_m = r.width_m;
    road.colour = ToRgb(r.colour);
    c.roads.push_back(road);
  }
  c.lighting.sun_dir_W = SunDirection_W(sc.lighting.sun_azimuth_deg, sc.lighting.sun_elevation_deg);
  c.lighting.sun_intensity = sc.lighting.sun_intensity;
  c.lighting.ambient = sc.lighting.ambient;
  c.lighting.sky = ToRgb(sc.lighting.sky);

  // Occluders: unit meshes scaled to their size, standing where the world placed them.
  const scenario::OccluderSpec default_occluder;
  c.max_top_z_m = g.max_height_m();
  for (const auto& om : world.occluders()) {
    c.max_top_z_m = std::max(c.max_top_z_m, om.base_z_m + om.height_m);
    const auto& spec = om.spec;
    const std::string mesh = spec.mesh.empty() ? scenario::DefaultMesh(spec.kind) : spec.mesh;
    auto model = Load(sc, library, mesh, "occluder '" + spec.id + "'");
    assets::Look look;
    Eigen::Vector3d scale;
    if (spec.kind == scenario::OccluderKind::kTree) {
      // Trees keep the file's greens unless the scenario gives them a colour of their own.
      look = spec.colour == default_occluder.colour
                 ? assets::StaticLook(*model, "", spec.colour)
                 : assets::StaticLook(*model, "crown", spec.colour);
      scale = {spec.size_m[0], spec.size_m[0], spec.size_m[2]};
    } else {
      look = assets::StaticLook(
          *model, spec.kind == scenario::OccluderKind::kBuilding ? "walls" : "wall", spec.colour);
      scale = {spec.size_m[0], spec.size_m[1], om.height_m};
    }
    render::DrawItem item;
    item.model = model;
    item.X_WN = assets::PoseNodes(
        *model, assets::PlaceModel({spec.position_m[0], spec.position_m[1], om.base_z_m},
                                   spec.yaw_deg * M_PI / 180.0, scale));
    item.node_visible = look.node_visible;
    item.material_rgb = look.material_rgb;
    item.entity_id = 0;
    c.static_items.push_back(std::move(item));
  }

  // Entities: model and look once; pose per frame.
  for (const auto& spec : sc.entities) {
    const std::string mesh = spec.mesh.empty() ? scenario::DefaultMesh(spec.kind) : spec.mesh;
    EntityLook el;
    el.model = Load(sc, library, mesh, "entity '" + spec.id + "'");
    el.person = spec.kind != scenario::EntityKind::kVehicle;
    el.runner = spec.kind == scenario::EntityKind::kRunner;
    el.look = el.person ? assets::PersonLook(*el.model, spec.appearance)
                        : assets::VehicleLook(*el.model, spec.appearance);
    c.entities.push_back(std::move(el));
  }
  return c;
}

render::RenderScene BuildRenderScene(const SceneContent& c, const world::WorldModel& world,
                                     const world::WorldState& state,
                                     const geometry::PinholeCamera& camera) {
  render::RenderScene scene(camera);
  // Near plane as far out as nothing can come closer (half the camera's height above the
  // highest point, entities <= 5 m tall): depth precision at 500 m is then millimetres, and
  // feet on the ground do not z-fight.
  scene.near_m = std::clamp(0.5 * (camera.pose().p_WC.z() - c.max_top_z_m - 5.0), 1.0, 200.0);
  scene.terrain = c.terrain;
  scene.roads = c.roads;
  scene.lighting = c.lighting;
  scene.items = c.static_items;
  for (size_t k = 0; k < state.entities.size(); ++k) {
    const world::EntityState& es = state.entities[k];
    if (!es.active) continue;
    const EntityLook& el = c.entities[k];
    render::DrawItem item;
    item.model = el.model;
    // Drawn 7 cm up: roads are drawn 5 cm above the terrain (render/gl_renderer.cc), and soles
    // coplanar with the ground or a road would lose pixels to it (visibility < 1 in the open).
    Eigen::Vector3d p = es.p_W + Eigen::Vector3d(0, 0, 0.07);
    assets::NodeRotations rotations;
    if (el.person) {
      // Standing still, walking or running by the speed of the last step.
      const assets::Gait gait = es.speed_mps < 0.2 ? assets::Gait::kStand
                                : (el.runner || es.speed_mps > 2.5) ? assets::Gait::kRun
                                                                    : assets::Gait::kWalk;
      const assets::JointAngles angles = assets::GaitAngles(gait, es.gait_phase_rad);
      rotations = assets::GaitRotations(angles);
      p.z() += angles.bob_m;
    }
    item.X_WN = assets::PoseNodes(*el.model, assets::PlaceModel(p, es.yaw_rad, el.look.scale), rotations);
    item.node_visible = el.look.node_visible;
    item.material_rgb = el.look.material_rgb;
    item.entity_id = uint32_t(k + 1);
    scene.items.push_back(std::move(item));
  }
  (void)world;
  return scene;
}

}  // namespace skytrack::sim::pipeline
