#pragma once
// Terrain heights: the rolling-hills function of a scenario and the sampled grid that both the
// Bullet height field (collision, ground ray tests) and the renderer's terrain mesh are built from,
// so an entity stands exactly on the drawn ground.
#include <vector>

#include "scenario/scenario.h"

namespace skytrack::sim::world {

// Rolling hills, heights relative to the ENU origin (up_m = 0 at the origin's altitude):
//   h(e, n) = A/2 * ( sin(2 pi e / L) * cos(2 pi n / (1.3 L)) + sin(2 pi (e + n) / (2.1 L)) )
// with A = hill_amplitude_m, L = hill_wavelength_m; |h| <= A. Flat terrain: h = 0.
double RollingHillsHeight_m(const scenario::TerrainSpec& spec, double east_m, double north_m);

// Heights sampled on a regular grid covering the terrain extent (centred on the origin).
// Sample (i, j) lies at east = east0_m + i * spacing_m, north = north0_m + j * spacing_m and is
// stored at heights_m[j * nx + i]. Each grid cell is split into two triangles along the diagonal
// from (i, j) to (i+1, j+1), as the renderer's terrain mesh (render::Terrain) does; the Bullet
// height field is built with flipQuadEdges so its triangles are the same, and drawn and collision
// ground coincide.
struct TerrainGrid {
  int nx = 2, ny = 2;
  double east0_m = 0, north0_m = 0, spacing_m = 1;
  std::vector<float> heights_m;   // nx * ny

  double east_extent_m() const { return (nx - 1) * spacing_m; }
  double north_extent_m() const { return (ny - 1) * spacing_m; }
  float min_height_m() const;
  float max_height_m() const;
  // Height of the triangulated grid surface at (east, north); clamped to the grid's edge outside.
  double Height_m(double east_m, double north_m) const;
};

// Samples the scenario terrain. Flat terrain gives a 2x2 grid of zeros over the extent.
TerrainGrid MakeTerrainGrid(const scenario::TerrainSpec& spec);

}  // namespace skytrack::sim::world
