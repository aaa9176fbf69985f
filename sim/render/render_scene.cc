#include "sim/render/render_scene.h"

#include <algorithm>
#include <cmath>

namespace skytrack::sim::render {

std::string ToString(GroundTexture texture) {
  switch (texture) {
    case GroundTexture::kNone: return "none";
    case GroundTexture::kGrass: return "grass";
    case GroundTexture::kDirt: return "dirt";
    case GroundTexture::kAsphalt: return "asphalt";
  }
  return "?";
}

std::optional<GroundTexture> ParseGroundTexture(const std::string& name) {
  for (GroundTexture t : {GroundTexture::kNone, GroundTexture::kGrass, GroundTexture::kDirt,
                          GroundTexture::kAsphalt})
    if (ToString(t) == name) return t;
  return std::nullopt;
}

Terrain Terrain::Flat(double size_x_m, double size_y_m, Rgb colour, GroundTexture texture) {
  Terrain t;
  t.x0_m = -size_x_m / 2;
  t.y0_m = -size_y_m / 2;
  t.spacing_x_m = size_x_m;
  t.spacing_y_m = size_y_m;
  t.nx = t.ny = 2;
  t.heights_m.assign(4, 0.0f);
  t.colour = colour;
  t.texture = texture;
  return t;
}

double Terrain::HeightAt_m(double x_m, double y_m) const {
  if (nx < 2 || ny < 2 || heights_m.size() != static_cast<size_t>(nx) * ny) return 0.0;
  const double fx = std::clamp((x_m - x0_m) / spacing_x_m, 0.0, nx - 1.0);
  const double fy = std::clamp((y_m - y0_m) / spacing_y_m, 0.0, ny - 1.0);
  const int i = std::min(static_cast<int>(fx), nx - 2), j = std::min(static_cast<int>(fy), ny - 2);
  const double u = fx - i, v = fy - j;
  auto h = [&](int a, int b) { return static_cast<double>(heights_m[b * nx + a]); };
  // Linear on the cell's two triangles split along (i,j)-(i+1,j+1).
  if (u >= v) return h(i, j) + u * (h(i + 1, j) - h(i, j)) + v * (h(i + 1, j + 1) - h(i + 1, j));
  return h(i, j) + v * (h(i, j + 1) - h(i, j)) + u * (h(i + 1, j + 1) - h(i, j + 1));
}

bool Terrain::operator==(const Terrain& o) const {
  return x0_m == o.x0_m && y0_m == o.y0_m && spacing_x_m == o.spacing_x_m &&
         spacing_y_m == o.spacing_y_m && nx == o.nx && ny == o.ny && heights_m == o.heights_m &&
         colour == o.colour && texture == o.texture;
}

bool Road::operator==(const Road& o) const {
  return centre_m == o.centre_m && width_m == o.width_m && colour == o.colour;
}

}  // namespace skytrack::sim::render
