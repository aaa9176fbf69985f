#include "tools/make-assets/primitives.h"

#include <cmath>

namespace skytrack::tools::make_assets {
namespace {

V3 Sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 Cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
V3 Normalised(const V3& a) {
  const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  return n > 0 ? V3{a[0] / n, a[1] / n, a[2] / n} : V3{0, 0, 1};
}
uint32_t AddVertex(Primitive* p, const V3& x, const V3& n) {
  p->positions.push_back(x);
  p->normals.push_back(n);
  return static_cast<uint32_t>(p->positions.size() - 1);
}
// Flat quad a,b,c,d counter-clockwise seen from outside.
void AddQuad(Primitive* p, const V3& a, const V3& b, const V3& c, const V3& d) {
  const V3 n = Normalised(Cross(Sub(b, a), Sub(c, a)));
  const uint32_t i0 = AddVertex(p, a, n), i1 = AddVertex(p, b, n), i2 = AddVertex(p, c, n),
                 i3 = AddVertex(p, d, n);
  p->indices.insert(p->indices.end(), {i0, i1, i2, i0, i2, i3});
}
constexpr double kPi = 3.14159265358979323846;

}  // namespace

void AddBox(Primitive* p, const V3& lo, const V3& hi, unsigned faces) {
  const std::array<V3, 8> c = {V3{lo[0], lo[1], lo[2]}, V3{hi[0], lo[1], lo[2]},
                               V3{hi[0], hi[1], lo[2]}, V3{lo[0], hi[1], lo[2]},
                               V3{lo[0], lo[1], hi[2]}, V3{hi[0], lo[1], hi[2]},
                               V3{hi[0], hi[1], hi[2]}, V3{lo[0], hi[1], hi[2]}};
  AddHexahedron(p, c, faces);
}

void AddHexahedron(Primitive* p, const std::array<V3, 8>& c, unsigned faces) {
  if (faces & 1u) AddQuad(p, c[0], c[4], c[7], c[3]);   // -x
  if (faces & 2u) AddQuad(p, c[1], c[2], c[6], c[5]);   // +x
  if (faces & 4u) AddQuad(p, c[0], c[1], c[5], c[4]);   // -y
  if (faces & 8u) AddQuad(p, c[2], c[3], c[7], c[6]);   // +y
  if (faces & 16u) AddQuad(p, c[0], c[3], c[2], c[1]);  // bottom
  if (faces & 32u) AddQuad(p, c[4], c[5], c[6], c[7]);  // top
}

void AddCylinder(Primitive* p, const V3& base, const V3& axis_in, double length, double r0,
                 double r1, int segments, bool cap0, bool cap1) {
  const V3 axis = Normalised(axis_in);
  // An orthonormal pair (e1, e2) perpendicular to the axis, with e1 x e2 = axis.
  const V3 helper = std::fabs(axis[2]) < 0.9 ? V3{0, 0, 1} : V3{1, 0, 0};
  const V3 e1 = Normalised(Cross(helper, axis));
  const V3 e2 = Cross(axis, e1);
  const V3 top = {base[0] + axis[0] * length, base[1] + axis[1] * length,
                  base[2] + axis[2] * length};
  // Side normals of a frustum tilt by the slope (r0 - r1) / length.
  const double slope = (r0 - r1) / length;
  std::vector<uint32_t> ring0, ring1;
  for (int k = 0; k < segments; ++k) {
    const double a = 2 * kPi * k / segments;
    const V3 d = {std::cos(a) * e1[0] + std::sin(a) * e2[0], std::cos(a) * e1[1] + std::sin(a) * e2[1],
                  std::cos(a) * e1[2] + std::sin(a) * e2[2]};
    const V3 n = Normalised({d[0] + axis[0] * slope, d[1] + axis[1] * slope, d[2] + axis[2] * slope});
    ring0.push_back(AddVertex(p, {base[0] + r0 * d[0], base[1] + r0 * d[1], base[2] + r0 * d[2]}, n));
    ring1.push_back(AddVertex(p, {top[0] + r1 * d[0], top[1] + r1 * d[1], top[2] + r1 * d[2]}, n));
  }
  for (int k = 0; k < segments; ++k) {
    const int k1 = (k + 1) % segments;
    p->indices.insert(p->indices.end(), {ring0[k], ring0[k1], ring1[k1], ring0[k], ring1[k1], ring1[k]});
  }
  // Caps as triangle fans (segments - 2 triangles each).
  auto cap = [&](const V3& centre, double r, bool up) {
    const V3 n = up ? axis : V3{-axis[0], -axis[1], -axis[2]};
    std::vector<uint32_t> ring;
    for (int k = 0; k < segments; ++k) {
      const double a = 2 * kPi * k / segments;
      const V3 d = {std::cos(a) * e1[0] + std::sin(a) * e2[0], std::cos(a) * e1[1] + std::sin(a) * e2[1],
                    std::cos(a) * e1[2] + std::sin(a) * e2[2]};
      ring.push_back(AddVertex(p, {centre[0] + r * d[0], centre[1] + r * d[1], centre[2] + r * d[2]}, n));
    }
    for (int k = 1; k + 1 < segments; ++k) {
      if (up) p->indices.insert(p->indices.end(), {ring[0], ring[k], ring[k + 1]});
      else p->indices.insert(p->indices.end(), {ring[0], ring[k + 1], ring[k]});
    }
  };
  if (cap0 && r0 > 0) cap(base, r0, false);
  if (cap1 && r1 > 0) cap(top, r1, true);
}

void AddEllipsoid(Primitive* p, const V3& c, const V3& r, int slices, int stacks, double bumps) {
  const uint32_t first = static_cast<uint32_t>(p->positions.size());
  for (int i = 0; i <= stacks; ++i) {
    const double theta = kPi * i / stacks;  // from the top pole
    for (int k = 0; k <= slices; ++k) {
      const double phi = 2 * kPi * (k % slices) / slices;
      V3 d = {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
      // Deterministic lumps: low-order spherical harmonics-like pattern.
      const double s = 1.0 + bumps * (std::sin(3 * phi) * std::sin(2 * theta) +
                                       0.5 * std::cos(5 * phi + 1.3) * std::sin(3 * theta));
      const V3 x = {c[0] + s * r[0] * d[0], c[1] + s * r[1] * d[1], c[2] + s * r[2] * d[2]};
      const V3 n = Normalised({d[0] / r[0], d[1] / r[1], d[2] / r[2]});
      AddVertex(p, x, n);
    }
  }
  const uint32_t row = static_cast<uint32_t>(slices + 1);
  for (int i = 0; i < stacks; ++i) {
    for (int k = 0; k < slices; ++k) {
      const uint32_t a = first + i * row + k, b = a + 1, cc = a + row, d = cc + 1;
      if (i != 0) p->indices.insert(p->indices.end(), {a, cc, b});
      if (i != stacks - 1) p->indices.insert(p->indices.end(), {b, cc, d});
    }
  }
}

}  // namespace skytrack::tools::make_assets
