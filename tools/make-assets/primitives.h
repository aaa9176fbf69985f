#pragma once
// Triangle-mesh primitives for the procedural assets: boxes, hexahedra, cylinders, ellipsoids.
// Coordinates are metres in the node frame (x forward, y left, z up).
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace skytrack::tools::make_assets {

using V3 = std::array<double, 3>;

// One glTF primitive: a triangle list with one material.
struct Primitive {
  std::vector<V3> positions;
  std::vector<V3> normals;
  std::vector<uint32_t> indices;
  int material = 0;

  size_t triangle_count() const { return indices.size() / 3; }
};

// Axis-aligned box from lo to hi; faces listed in `faces` (bit 0..5: -x,+x,-y,+y,-z,+z).
void AddBox(Primitive* p, const V3& lo, const V3& hi, unsigned faces = 0x3f);
// Convex hexahedron from 8 corners: bottom face c[0..3] and top face c[4..7], each
// counter-clockwise seen from above, c[4+k] above c[k]; flat-shaded; `faces` as AddBox
// (0 -x side c0c3, 1 +x side c1c2, 2 -y side c0c1, 3 +y side c2c3, 4 bottom, 5 top).
void AddHexahedron(Primitive* p, const std::array<V3, 8>& c, unsigned faces = 0x3f);
// Cylinder (or cone frustum) from base centre `base` along unit `axis` for `length`, radii
// r0 at the base and r1 at the top; smooth sides, flat caps where cap0/cap1.
void AddCylinder(Primitive* p, const V3& base, const V3& axis, double length, double r0,
                 double r1, int segments, bool cap0 = true, bool cap1 = true);
// Ellipsoid centred at c with semi-axes r; `bumps` > 0 perturbs the radius with a fixed
// deterministic pattern (tree crowns).
void AddEllipsoid(Primitive* p, const V3& c, const V3& r, int slices, int stacks,
                  double bumps = 0.0);

}  // namespace skytrack::tools::make_assets
