#pragma once
// A minimal glTF 2.0 writer: nodes with translations and meshes, PBR base-colour materials, one
// embedded base64 buffer. Output is deterministic (sorted JSON keys, fixed float formatting).
#include <array>
#include <deque>
#include <string>
#include <vector>

#include "tools/make-assets/primitives.h"

namespace skytrack::tools::make_assets {

struct GltfMaterial {
  std::string name;
  std::array<double, 3> rgb;
};

struct GltfNode {
  std::string name;
  V3 translation = {0, 0, 0};        // of the node origin in its parent's frame
  std::deque<Primitive> primitives;  // deque: references stay valid while adding // the node's mesh (may be empty)
  std::vector<int> children;         // indices into GltfAsset::nodes
};

struct GltfAsset {
  std::vector<GltfMaterial> materials;
  std::vector<GltfNode> nodes;       // nodes[0] is the scene root
  size_t triangle_count() const;
};

// The .gltf text. We build in the project's frame (z up, x forward); glTF is y up, so the
// root node carries a rotation of -90 deg about x (our z -> glTF y). Viewers show the asset
// upright; sim/assets' loader applies the inverse (glTF y up -> z up) to every file it loads.
std::string WriteGltf(const GltfAsset& asset);

}  // namespace skytrack::tools::make_assets
