#pragma once
// What to draw in one frame, as plain values (STYLE.md 5: building the scene is separate from
// drawing it). The simulator fills a RenderScene from its world state; a Renderer draws it.
// Frames: world W is local East-North-Up, metres, z up (geometry/README.md "Conventions").
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/camera.h"
#include "sim/assets/model.h"

namespace skytrack::sim::render {

using Rgb = assets::Rgb;  // linear RGB, each in [0,1]

// One model instance: an entity (walker, vehicle) or a static occluder (building, tree, wall).
struct DrawItem {
  assets::ModelHandle model;             // required
  std::vector<Eigen::Matrix4d> X_WN;     // world transform of every model node (model.nodes order)
  std::vector<bool> node_visible;        // one per node; empty = all visible
  std::vector<Rgb> material_rgb;         // one per model material; empty = the file's colours
  uint32_t entity_id = 0;                // id-buffer value; 0 = not an entity (occludes, writes 0)
};

// Procedural ground textures (colour variation computed in the fragment shader from the world
// position, so the ground shows texture at any zoom without an image file).
enum class GroundTexture { kNone, kGrass, kDirt, kAsphalt };

std::string ToString(GroundTexture texture);
// "none", "grass", "dirt", "asphalt"; nullopt for anything else.
std::optional<GroundTexture> ParseGroundTexture(const std::string& name);

// Terrain as a regular height-field grid: vertex (i, j) is at
//   (x0_m + i * spacing_m, y0_m + j * spacing_m, heights_m[j * nx + i]), 0 <= i < nx, 0 <= j < ny.
// A flat ground is a 2 x 2 grid (Flat()).
struct Terrain {
  double x0_m = -200, y0_m = -200;
  double spacing_x_m = 400, spacing_y_m = 400;
  int nx = 2, ny = 2;
  std::vector<float> heights_m = {0, 0, 0, 0};
  Rgb colour = {0.30f, 0.45f, 0.20f};
  GroundTexture texture = GroundTexture::kGrass;

  // A flat square-cornered ground of size_x_m x size_y_m centred on the origin at height 0.
  static Terrain Flat(double size_x_m, double size_y_m, Rgb colour, GroundTexture texture);
  // Height at (x, y) on the triangles the renderer draws (each cell split along its
  // (i,j)-(i+1,j+1) diagonal); clamps outside the grid.
  double HeightAt_m(double x_m, double y_m) const;
  bool operator==(const Terrain& other) const;
};

// A flat strip on the terrain (road, track), drawn draped on the ground, slightly above it.
struct Road {
  std::vector<std::array<double, 2>> centre_m;  // centre line {x_m, y_m}, at least 2 points
  double width_m = 6;
  Rgb colour = {0.25f, 0.25f, 0.27f};
  bool operator==(const Road& other) const;
};

struct Lighting {
  Eigen::Vector3d sun_dir_W = Eigen::Vector3d(0.5, -0.5, 0.7071).normalized();  // toward the sun
  double sun_intensity = 1.0;      // Lambert term: colour * (ambient + intensity * max(0, n.l))
  double ambient = 0.35;
  Rgb sky = {0.55f, 0.70f, 0.90f};  // clear colour
};

struct RenderScene {
  explicit RenderScene(geometry::PinholeCamera cam) : camera(std::move(cam)) {}

  geometry::PinholeCamera camera;  // intrinsics size must equal the renderer's size
  double near_m = 1.0;             // clip planes, 0 < near_m < far_m
  double far_m = 20000.0;
  std::vector<DrawItem> items;
  Terrain terrain;
  std::vector<Road> roads;
  Lighting lighting;
};

}  // namespace skytrack::sim::render
