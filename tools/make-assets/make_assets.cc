// make-assets: writes the project's procedural meshes as glTF 2.0 into a folder.
//   make-assets --out scenes
// Files: person.gltf, car.gltf, truck.gltf, tree.gltf, building.gltf, wall.gltf (see
// scenes/README.md for their frames, node and material names).
// Output is deterministic: the same program writes byte-identical files.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "tools/make-assets/gltf_writer.h"
#include "tools/make-assets/primitives.h"

namespace skytrack::tools::make_assets {
namespace {

// Adds a node with the given parent and returns its index.
int AddNode(GltfAsset* a, int parent, const std::string& name, const V3& translation) {
  a->nodes.push_back(GltfNode{name, translation, {}, {}});
  const int i = static_cast<int>(a->nodes.size() - 1);
  if (parent >= 0) a->nodes[parent].children.push_back(i);
  return i;
}

Primitive& Prim(GltfAsset* a, int node, int material) {
  a->nodes[node].primitives.push_back(Primitive{});
  a->nodes[node].primitives.back().material = material;
  return a->nodes[node].primitives.back();
}

constexpr V3 kDown = {0, 0, -1};
constexpr V3 kUp = {0, 0, 1};

// A person 1.75 m tall standing on z = 0, facing +x, y to the left. Joint pivots (node origins)
// at hips, knees, shoulders and elbows; the head pivots at the neck. Proportions after the
// usual anthropometric fractions of stature (hip 0.53 H, shoulder 0.82 H, knee 0.27 H).
GltfAsset Person() {
  GltfAsset a;
  enum { kShirt, kTrousers, kSkin, kHat, kShoes, kSleeves, kBag, kHair };
  // "sleeves" (the forearms) is skin-coloured in the file: short sleeves unless a look says
  // otherwise. The "bag" and "hair" nodes are hidden unless a look shows them.
  a.materials = {{"shirt", {0.2, 0.3, 0.7}},  {"trousers", {0.15, 0.15, 0.2}},
                 {"skin", {0.8, 0.62, 0.5}},  {"hat", {0.8, 0.1, 0.1}},
                 {"shoes", {0.08, 0.08, 0.08}}, {"sleeves", {0.8, 0.62, 0.5}},
                 {"bag", {0.25, 0.2, 0.15}},  {"hair", {0.15, 0.1, 0.06}}};
  const int root = AddNode(&a, -1, "person", {0, 0, 0});
  const int pelvis = AddNode(&a, root, "pelvis", {0, 0, 0.93});
  AddBox(&Prim(&a, pelvis, kTrousers), {-0.11, -0.17, -0.08}, {0.11, 0.17, 0.10});

  const int torso = AddNode(&a, pelvis, "torso", {0, 0, 0.10});
  {
    Primitive& p = Prim(&a, torso, kShirt);
    AddHexahedron(&p, {V3{-0.11, -0.16, 0}, V3{0.11, -0.16, 0}, V3{0.11, 0.16, 0}, V3{-0.11, 0.16, 0},
                       V3{-0.12, -0.20, 0.40}, V3{0.12, -0.20, 0.40}, V3{0.12, 0.20, 0.40},
                       V3{-0.12, 0.20, 0.40}},
                  0x2f);  // no bottom (inside the pelvis)
    AddHexahedron(&p, {V3{-0.12, -0.20, 0.40}, V3{0.12, -0.20, 0.40}, V3{0.12, 0.20, 0.40},
                       V3{-0.12, 0.20, 0.40}, V3{-0.09, -0.15, 0.47}, V3{0.09, -0.15, 0.47},
                       V3{0.09, 0.15, 0.47}, V3{-0.09, 0.15, 0.47}},
                  0x2f);
    AddCylinder(&Prim(&a, torso, kSkin), {0, 0, 0.46}, kUp, 0.09, 0.05, 0.045, 10, false, false);
  }
  const int head = AddNode(&a, torso, "head", {0, 0, 0.54});
  AddEllipsoid(&Prim(&a, head, kSkin), {0.01, 0, 0.08}, {0.10, 0.085, 0.10}, 16, 10);
  const int hat = AddNode(&a, head, "hat", {0, 0, 0.13});
  {
    Primitive& p = Prim(&a, hat, kHat);
    AddCylinder(&p, {0.03, 0, 0}, kUp, 0.015, 0.15, 0.15, 16);
    AddCylinder(&p, {0.0, 0, 0.015}, kUp, 0.09, 0.10, 0.085, 16);
  }
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? 1.0 : -1.0;  // left is +y
    const std::string suffix = side == 0 ? "_l" : "_r";
    const int upper_arm = AddNode(&a, torso, "upper_arm" + suffix, {0, s * 0.215, 0.43});
    AddCylinder(&Prim(&a, upper_arm, kShirt), {0, 0, 0.03}, kDown, 0.33, 0.055, 0.045, 12);
    const int lower_arm = AddNode(&a, upper_arm, "lower_arm" + suffix, {0, 0, -0.29});
    AddCylinder(&Prim(&a, lower_arm, kSleeves), {0, 0, 0.01}, kDown, 0.26, 0.04, 0.032, 10);
    AddEllipsoid(&Prim(&a, lower_arm, kSkin), {0.005, 0, -0.30}, {0.03, 0.022, 0.055}, 8, 6);

    const int upper_leg = AddNode(&a, pelvis, "upper_leg" + suffix, {0, s * 0.095, -0.02});
    AddCylinder(&Prim(&a, upper_leg, kTrousers), {0, 0, 0.04}, kDown, 0.47, 0.085, 0.06, 12);
    const int lower_leg = AddNode(&a, upper_leg, "lower_leg" + suffix, {0, 0, -0.44});
    AddCylinder(&Prim(&a, lower_leg, kTrousers), {0, 0, 0.02}, kDown, 0.42, 0.056, 0.045, 12);
    AddBox(&Prim(&a, lower_leg, kShoes), {-0.05, -0.045, -0.47}, {0.17, 0.045, -0.39}, 0x2f);
  }
  // A backpack on the torso's back (-x) and a cap of hair over the top and back of the head.
  const int bag = AddNode(&a, torso, "bag", {-0.12, 0, 0});
  AddBox(&Prim(&a, bag, kBag), {-0.15, -0.14, 0.06}, {0.005, 0.14, 0.40});
  const int hair = AddNode(&a, head, "hair", {0, 0, 0});
  AddEllipsoid(&Prim(&a, hair, kHair), {-0.02, 0, 0.105}, {0.1, 0.092, 0.085}, 16, 10);
  return a;
}

// Wheels: cylinders with their axis along y, centred at (x, y, radius).
void AddWheel(GltfAsset* a, int parent, const std::string& name, double x, double y,
              double radius, double width, int tyre) {
  const int w = AddNode(a, parent, name, {x, y, radius});
  AddCylinder(&Prim(a, w, tyre), {0, -width / 2, 0}, {0, 1, 0}, width, radius, radius, 16);
}

// A compact car: 4.5 m long, 1.8 m wide, 1.45 m tall, facing +x, centred on the origin.
GltfAsset Car() {
  GltfAsset a;
  enum { kBody, kGlass, kTyre, kLight };
  a.materials = {{"body", {0.7, 0.1, 0.1}}, {"glass", {0.08, 0.12, 0.16}},
                 {"tyre", {0.04, 0.04, 0.04}}, {"light", {1.0, 0.95, 0.8}}};
  const int root = AddNode(&a, -1, "car", {0, 0, 0});
  const int body = AddNode(&a, root, "body", {0, 0, 0});
  Primitive& paint = Prim(&a, body, kBody);
  // Lower body, with a sloped bonnet and boot.
  AddHexahedron(&paint, {V3{-2.25, -0.9, 0.30}, V3{2.25, -0.9, 0.30}, V3{2.25, 0.9, 0.30},
                         V3{-2.25, 0.9, 0.30}, V3{-2.15, -0.88, 0.92}, V3{2.10, -0.88, 0.80},
                         V3{2.10, 0.88, 0.80}, V3{-2.15, 0.88, 0.92}});
  // Cabin: glass sides and screens under a painted roof.
  const std::array<V3, 8> cabin = {V3{-1.35, -0.84, 0.90}, V3{0.95, -0.84, 0.85},
                                   V3{0.95, 0.84, 0.85},   V3{-1.35, 0.84, 0.90},
                                   V3{-1.05, -0.74, 1.42}, V3{0.30, -0.74, 1.42},
                                   V3{0.30, 0.74, 1.42},   V3{-1.05, 0.74, 1.42}};
  AddHexahedron(&Prim(&a, body, kGlass), cabin, 0x0f);
  AddBox(&Prim(&a, body, kBody), {-1.07, -0.76, 1.42}, {0.32, 0.76, 1.45}, 0x3f);
  Primitive& lights = Prim(&a, body, kLight);
  for (double s : {-1.0, 1.0}) {
    AddBox(&lights, {2.10, s > 0 ? 0.55 : -0.80, 0.62}, {2.27, s > 0 ? 0.80 : -0.55, 0.76}, 0x2e);
    AddBox(&lights, {-2.27, s > 0 ? 0.60 : -0.82, 0.70}, {-2.20, s > 0 ? 0.82 : -0.60, 0.82}, 0x2d);
  }
  AddWheel(&a, root, "wheel_fl", 1.40, 0.79, 0.32, 0.22, kTyre);
  AddWheel(&a, root, "wheel_fr", 1.40, -0.79, 0.32, 0.22, kTyre);
  AddWheel(&a, root, "wheel_rl", -1.40, 0.79, 0.32, 0.22, kTyre);
  AddWheel(&a, root, "wheel_rr", -1.40, -0.79, 0.32, 0.22, kTyre);
  return a;
}

// A box truck: 7.5 m long, 2.5 m wide, 3.3 m tall, facing +x, centred on the origin.
GltfAsset Truck() {
  GltfAsset a;
  enum { kBody, kGlass, kTyre, kLight };
  a.materials = {{"body", {0.85, 0.85, 0.82}}, {"glass", {0.08, 0.12, 0.16}},
                 {"tyre", {0.04, 0.04, 0.04}}, {"light", {1.0, 0.95, 0.8}}};
  const int root = AddNode(&a, -1, "truck", {0, 0, 0});
  const int body = AddNode(&a, root, "body", {0, 0, 0});
  Primitive& paint = Prim(&a, body, kBody);
  // Cab: lower block and an upper block whose front face is the windscreen.
  AddBox(&paint, {2.00, -1.20, 0.55}, {3.75, 1.20, 1.70});
  const std::array<V3, 8> upper = {V3{2.00, -1.18, 1.70}, V3{3.70, -1.18, 1.70},
                                   V3{3.70, 1.18, 1.70},  V3{2.00, 1.18, 1.70},
                                   V3{2.00, -1.10, 2.85}, V3{3.35, -1.10, 2.85},
                                   V3{3.35, 1.10, 2.85},  V3{2.00, 1.10, 2.85}};
  AddHexahedron(&paint, upper, 0x3d);
  AddHexahedron(&Prim(&a, body, kGlass), upper, 0x02);
  // Cargo box.
  AddBox(&paint, {-3.75, -1.25, 0.75}, {1.95, 1.25, 3.30});
  // Chassis (dark, tyre material).
  AddBox(&Prim(&a, body, kTyre), {-3.70, -0.95, 0.45}, {3.70, 0.95, 0.75}, 0x3f);
  Primitive& lights = Prim(&a, body, kLight);
  for (double s : {-1.0, 1.0})
    AddBox(&lights, {3.74, s > 0 ? 0.75 : -1.05, 0.80}, {3.78, s > 0 ? 1.05 : -0.75, 1.00}, 0x2e);
  const double r = 0.50, w = 0.30;
  AddWheel(&a, root, "wheel_fl", 2.90, 1.05, r, w, kTyre);
  AddWheel(&a, root, "wheel_fr", 2.90, -1.05, r, w, kTyre);
  AddWheel(&a, root, "wheel_ml", -1.60, 1.05, r, w, kTyre);
  AddWheel(&a, root, "wheel_mr", -1.60, -1.05, r, w, kTyre);
  AddWheel(&a, root, "wheel_rl", -2.70, 1.05, r, w, kTyre);
  AddWheel(&a, root, "wheel_rr", -2.70, -1.05, r, w, kTyre);
  return a;
}

// A unit tree: crown diameter 1 m, total height 1 m (scaled by the occluder's size_m).
GltfAsset Tree() {
  GltfAsset a;
  enum { kTrunk, kCrown };
  a.materials = {{"trunk", {0.35, 0.25, 0.15}}, {"crown", {0.15, 0.35, 0.12}}};
  const int root = AddNode(&a, -1, "tree", {0, 0, 0});
  const int trunk = AddNode(&a, root, "trunk", {0, 0, 0});
  AddCylinder(&Prim(&a, trunk, kTrunk), {0, 0, 0}, kUp, 0.45, 0.07, 0.05, 8, false, true);
  const int crown = AddNode(&a, root, "crown", {0, 0, 0});
  AddEllipsoid(&Prim(&a, crown, kCrown), {0, 0, 0.645}, {0.47, 0.47, 0.33}, 14, 9, 0.07);
  return a;
}

// A unit building: 1 x 1 x 1 m box on z = 0 centred on the origin; walls and a roof.
GltfAsset Building() {
  GltfAsset a;
  enum { kWalls, kRoof };
  a.materials = {{"walls", {0.6, 0.55, 0.5}}, {"roof", {0.45, 0.3, 0.25}}};
  const int root = AddNode(&a, -1, "building", {0, 0, 0});
  const int b = AddNode(&a, root, "box", {0, 0, 0});
  AddBox(&Prim(&a, b, kWalls), {-0.5, -0.5, 0}, {0.5, 0.5, 1}, 0x0f);
  AddBox(&Prim(&a, b, kRoof), {-0.5, -0.5, 0}, {0.5, 0.5, 1}, 0x20);
  return a;
}

// A unit wall: 1 x 1 x 1 m box on z = 0 centred on the origin (scaled to length, thickness,
// height).
GltfAsset Wall() {
  GltfAsset a;
  a.materials = {{"wall", {0.55, 0.52, 0.48}}};
  const int root = AddNode(&a, -1, "wall", {0, 0, 0});
  const int b = AddNode(&a, root, "box", {0, 0, 0});
  AddBox(&Prim(&a, b, 0), {-0.5, -0.5, 0}, {0.5, 0.5, 1}, 0x2f);
  return a;
}

int Main(int argc, char** argv) {
  std::string out;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
      out = argv[++i];
    } else if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::cout << "usage: make-assets --out DIR\n"
                   "Writes person.gltf, car.gltf, truck.gltf, tree.gltf, building.gltf and "
                   "wall.gltf (glTF 2.0, embedded buffers) into DIR.\n";
      return 0;
    } else {
      std::cerr << "make-assets: error: unknown argument '" << argv[i]
                << "' (usage: make-assets --out DIR)\n";
      return 2;
    }
  }
  if (out.empty()) {
    std::cerr << "make-assets: error: --out DIR is required\n";
    return 2;
  }
  const std::pair<const char*, GltfAsset> assets[] = {
      {"person.gltf", Person()}, {"car.gltf", Car()},           {"truck.gltf", Truck()},
      {"tree.gltf", Tree()},     {"building.gltf", Building()}, {"wall.gltf", Wall()}};
  for (const auto& [name, asset] : assets) {
    const std::string path = out + "/" + name;
    std::ofstream f(path, std::ios::binary);
    if (!f) {
      std::cerr << "make-assets: error: " << path << ": cannot open for writing\n";
      return 2;
    }
    f << WriteGltf(asset);
    if (!f) {
      std::cerr << "make-assets: error: " << path << ": write failed\n";
      return 1;
    }
    std::cout << path << ": " << asset.nodes.size() << " nodes, " << asset.triangle_count()
              << " triangles\n";
  }
  return 0;
}

}  // namespace
}  // namespace skytrack::tools::make_assets

int main(int argc, char** argv) { return skytrack::tools::make_assets::Main(argc, argv); }
