#pragma once
// What to draw, from the world state (STYLE.md 5): the scenario's meshes and looks are loaded
// once (SceneContent); each frame BuildRenderScene poses the entities (placement, gait, look)
// and adds the static occluders, terrain, roads and light into a render::RenderScene.
#include <vector>

#include "geometry/camera.h"
#include "scenario/scenario.h"
#include "sim/assets/appearance.h"
#include "sim/assets/model.h"
#include "sim/render/render_scene.h"
#include "sim/world/world.h"

namespace skytrack::sim::pipeline {

struct EntityLook {
  assets::ModelHandle model;
  assets::Look look;
  bool person = true;
  bool runner = false;
};

struct SceneContent {
  render::Terrain terrain;
  std::vector<render::Road> roads;
  render::Lighting lighting;
  std::vector<render::DrawItem> static_items;  // occluders, posed once
  std::vector<EntityLook> entities;            // by entity index
  double max_top_z_m = 0;                      // highest terrain or occluder point (near plane)
};

// Loads every mesh the scenario names (resolved against its assets_dir) through `library` and
// places the occluders where `world` put them. A missing or unreadable mesh file is an
// InputError naming the file (and the entity or occluder that uses it).
SceneContent MakeSceneContent(const scenario::Scenario& scenario, const world::WorldModel& world,
                              assets::MeshLibrary* library);

// The scene of one frame: static items plus every active entity posed from `state`.
render::RenderScene BuildRenderScene(const SceneContent& content, const world::WorldModel& world,
                                     const world::WorldState& state,
                                     const geometry::PinholeCamera& camera);

// Sun direction (unit, toward the sun) from azimuth clockwise from north and elevation.
Eigen::Vector3d SunDirection_W(double azimuth_deg, double elevation_deg);

}  // namespace skytrack::sim::pipeline
