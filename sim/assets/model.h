#pragma once
// Meshes loaded from files (glTF, OBJ, ... through assimp): the node hierarchy, per-node meshes
// and materials, as plain values. A Model is built once and then shared read-only
// (ModelHandle); the renderer uploads each Model's meshes to the GPU once and caches them.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace skytrack::sim::assets {

using Rgb = std::array<float, 3>;    // linear RGB, each in [0,1]
using Vec3f = std::array<float, 3>;

struct Material {
  std::string name;                  // e.g. "shirt", "body"
  Rgb base_rgb = {0.8f, 0.8f, 0.8f}; // glTF baseColorFactor (or the diffuse colour)
};

// One triangle mesh in its node's frame N.
struct Mesh {
  std::vector<Vec3f> positions_N_m;  // vertex positions in the node frame, metres
  std::vector<Vec3f> normals_N;      // unit vertex normals, same count as positions
  std::vector<uint32_t> indices;     // triangle list, 3 per triangle
  int material_index = 0;            // into Model::materials
  Vec3f bounds_min_N_m = {0, 0, 0};  // axis-aligned bounds of positions_N_m
  Vec3f bounds_max_N_m = {0, 0, 0};

  size_t triangle_count() const { return indices.size() / 3; }
};

// A node of the hierarchy. X_PN is the node's pose (and scale) in its parent's frame; the
// node's origin is its joint pivot (hips, knees, shoulders, elbows for person.gltf).
struct Node {
  std::string name;
  int parent = -1;                   // index into Model::nodes; -1 for the root
  Eigen::Matrix4d X_PN = Eigen::Matrix4d::Identity();
  std::vector<int> meshes;           // indices into Model::meshes
};

struct Model {
  std::string source_path;           // the file it was loaded from
  std::vector<Node> nodes;           // parents come before their children; nodes[0] is the root
  std::vector<Mesh> meshes;
  std::vector<Material> materials;

  // Index of the node / material with this name, or -1.
  int FindNode(const std::string& name) const;
  int FindMaterial(const std::string& name) const;
  size_t triangle_count() const;
};

using ModelHandle = std::shared_ptr<const Model>;

// Loads a mesh file with assimp (triangulated, normals generated where missing; no
// pre-transforming, so the node hierarchy is kept as in the file).
// Throws skytrack::InputError naming the file when it is missing or cannot be read.
ModelHandle LoadModel(const std::string& path);

// Loads models on first use and keeps them, keyed by resolved path. Thread-safe.
class MeshLibrary final {
 public:
  // Relative paths given to Get are resolved against base_dir (e.g. the scenario's assets_dir).
  explicit MeshLibrary(std::string base_dir = "");

  // The model at `file` (absolute, or relative to base_dir); loads it on first call.
  // Throws InputError (see LoadModel).
  ModelHandle Get(const std::string& file);

  const std::string& base_dir() const { return base_dir_; }
  size_t size() const;

 private:
  std::string base_dir_;
  mutable std::mutex mutex_;
  std::map<std::string, ModelHandle> cache_;
};

}  // namespace skytrack::sim::assets
