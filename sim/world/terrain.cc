#include "sim/world/terrain.h"

#include <algorithm>
#include <cmath>

namespace skytrack::sim::world {

double RollingHillsHeight_m(const scenario::TerrainSpec& spec, double east_m, double north_m) {
  if (spec.kind == scenario::TerrainKind::kFlat) return 0.0;
  const double L = spec.hill_wavelength_m;
  const double k = 2.0 * M_PI / L;
  return 0.5 * spec.hill_amplitude_m *
         (std::sin(k * east_m) * std::cos(k * north_m / 1.3) +
          std::sin(k * (east_m + north_m) / 2.1));
}

float TerrainGrid::min_height_m() const {
  return heights_m.empty() ? 0.f : *std::min_element(heights_m.begin(), heights_m.end());
}
float TerrainGrid::max_height_m() const {
  return heights_m.empty() ? 0.f : *std::max_element(heights_m.begin(), heights_m.end());
}

double TerrainGrid::Height_m(double east_m, double north_m) const {
  // Cell and local coordinates in [0,1]^2, clamped to the grid.
  const double gx = std::clamp((east_m - east0_m) / spacing_m, 0.0, double(nx - 1));
  const double gy = std::clamp((north_m - north0_m) / spacing_m, 0.0, double(ny - 1));
  const int i = std::min(int(gx), nx - 2);
  const int j = std::min(int(gy), ny - 2);
  const double fx = gx - i, fy = gy - j;
  const double h00 = heights_m[j * nx + i], h10 = heights_m[j * nx + i + 1];
  const double h01 = heights_m[(j + 1) * nx + i], h11 = heights_m[(j + 1) * nx + i + 1];
  // Diagonal (i,j)-(i+1,j+1): triangles {00,10,11} below it and {00,01,11} above it.
  if (fx >= fy) return h00 + fx * (h10 - h00) + fy * (h11 - h10);
  return h00 + fy * (h01 - h00) + fx * (h11 - h01);
}

TerrainGrid MakeTerrainGrid(const scenario::TerrainSpec& spec) {
  TerrainGrid g;
  const bool flat = spec.kind == scenario::TerrainKind::kFlat;
  if (flat) {
    g.nx = g.ny = 2;
    g.spacing_m = std::max(spec.size_m[0], spec.size_m[1]);
  } else {
    g.spacing_m = spec.grid_spacing_m;
    g.nx = std::max(2, int(std::ceil(spec.size_m[0] / spec.grid_spacing_m)) + 1);
    g.ny = std::max(2, int(std::ceil(spec.size_m[1] / spec.grid_spacing_m)) + 1);
  }
  g.east0_m = -0.5 * (g.nx - 1) * g.spacing_m;
  g.north0_m = -0.5 * (g.ny - 1) * g.spacing_m;
  g.heights_m.resize(size_t(g.nx) * g.ny);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      g.heights_m[size_t(j) * g.nx + i] = float(
          RollingHillsHeight_m(spec, g.east0_m + i * g.spacing_m, g.north0_m + j * g.spacing_m));
  return g;
}

}  // namespace skytrack::sim::world
