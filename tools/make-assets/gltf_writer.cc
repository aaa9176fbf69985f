#include "tools/make-assets/gltf_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include <nlohmann/json.hpp>

namespace skytrack::tools::make_assets {
namespace {

using nlohmann::json;

// Round to 6 decimals so files are stable and small (micrometre precision).
double R6(double x) {
  const double r = std::round(x * 1e6) / 1e6;
  return r == 0 ? 0.0 : r;  // no "-0.0"
}

std::string Base64(const std::vector<uint8_t>& data) {
  static const char* kChars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  for (size_t i = 0; i < data.size(); i += 3) {
    uint32_t v = uint32_t(data[i]) << 16;
    if (i + 1 < data.size()) v |= uint32_t(data[i + 1]) << 8;
    if (i + 2 < data.size()) v |= uint32_t(data[i + 2]);
    out += kChars[(v >> 18) & 63];
    out += kChars[(v >> 12) & 63];
    out += i + 1 < data.size() ? kChars[(v >> 6) & 63] : '=';
    out += i + 2 < data.size() ? kChars[v & 63] : '=';
  }
  return out;
}

class BufferBuilder {
 public:
  // Appends bytes aligned to 4 and returns a bufferView index.
  int AddView(const void* bytes, size_t n, int target, json* views) {
    while (data_.size() % 4) data_.push_back(0);
    const size_t offset = data_.size();
    data_.resize(offset + n);
    std::memcpy(data_.data() + offset, bytes, n);
    views->push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", n}, {"target", target}});
    return static_cast<int>(views->size() - 1);
  }
  const std::vector<uint8_t>& data() const { return data_; }

 private:
  std::vector<uint8_t> data_;
};

}  // namespace

size_t GltfAsset::triangle_count() const {
  size_t n = 0;
  for (const auto& node : nodes)
    for (const auto& p : node.primitives) n += p.triangle_count();
  return n;
}

std::string WriteGltf(const GltfAsset& asset) {
  constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
  constexpr int kFloat = 5126, kUnsignedShort = 5123, kUnsignedInt = 5125;
  json views = json::array(), accessors = json::array(), meshes = json::array(),
       nodes = json::array(), materials = json::array();
  BufferBuilder buffer;

  for (const auto& m : asset.materials) {
    materials.push_back({{"name", m.name},
                         {"pbrMetallicRoughness",
                          {{"baseColorFactor", {R6(m.rgb[0]), R6(m.rgb[1]), R6(m.rgb[2]), 1.0}},
                           {"metallicFactor", 0.0},
                           {"roughnessFactor", 0.9}}}});
  }

  for (size_t ni = 0; ni < asset.nodes.size(); ++ni) {
    const GltfNode& node = asset.nodes[ni];
    json jn = {{"name", node.name}};
    if (node.translation != V3{0, 0, 0})
      jn["translation"] = {R6(node.translation[0]), R6(node.translation[1]), R6(node.translation[2])};
    if (ni == 0) jn["rotation"] = {-std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)};  // z up -> y up
    if (!node.children.empty()) jn["children"] = node.children;
    if (!node.primitives.empty()) {
      json prims = json::array();
      for (const Primitive& p : node.primitives) {
        // Positions (with the min/max glTF requires) and normals as float VEC3.
        std::vector<float> pos, nrm;
        std::array<double, 3> lo{}, hi{};
        lo.fill(std::numeric_limits<double>::max());
        hi.fill(-std::numeric_limits<double>::max());
        for (size_t v = 0; v < p.positions.size(); ++v) {
          for (int k = 0; k < 3; ++k) {
            const float x = static_cast<float>(R6(p.positions[v][k]));
            pos.push_back(x);
            nrm.push_back(static_cast<float>(R6(p.normals[v][k])));
            lo[k] = std::min<double>(lo[k], x);
            hi[k] = std::max<double>(hi[k], x);
          }
        }
        const int pv = buffer.AddView(pos.data(), pos.size() * 4, kArrayBuffer, &views);
        accessors.push_back({{"bufferView", pv}, {"componentType", kFloat}, {"count", p.positions.size()},
                             {"type", "VEC3"}, {"min", lo}, {"max", hi}});
        const int pa = static_cast<int>(accessors.size() - 1);
        const int nv = buffer.AddView(nrm.data(), nrm.size() * 4, kArrayBuffer, &views);
        accessors.push_back({{"bufferView", nv}, {"componentType", kFloat}, {"count", p.positions.size()},
                             {"type", "VEC3"}});
        const int na = static_cast<int>(accessors.size() - 1);
        // Indices: 16-bit where they fit.
        int iv;
        int itype;
        if (p.positions.size() < 65536) {
          std::vector<uint16_t> idx(p.indices.begin(), p.indices.end());
          iv = buffer.AddView(idx.data(), idx.size() * 2, kElementArrayBuffer, &views);
          itype = kUnsignedShort;
        } else {
          iv = buffer.AddView(p.indices.data(), p.indices.size() * 4, kElementArrayBuffer, &views);
          itype = kUnsignedInt;
        }
        accessors.push_back({{"bufferView", iv}, {"componentType", itype}, {"count", p.indices.size()},
                             {"type", "SCALAR"}});
        const int ia = static_cast<int>(accessors.size() - 1);
        prims.push_back({{"attributes", {{"POSITION", pa}, {"NORMAL", na}}},
                         {"indices", ia},
                         {"material", p.material},
                         {"mode", 4}});
      }
      meshes.push_back({{"name", node.name}, {"primitives", prims}});
      jn["mesh"] = static_cast<int>(meshes.size() - 1);
    }
    nodes.push_back(jn);
  }

  json doc = {
      {"asset", {{"version", "2.0"}, {"generator", "skytrack make-assets"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", nodes},
      {"meshes", meshes},
      {"materials", materials},
      {"accessors", accessors},
      {"bufferViews", views},
      {"buffers",
       {{{"byteLength", buffer.data().size()},
         {"uri", "data:application/octet-stream;base64," + Base64(buffer.data())}}}},
  };
  return doc.dump(1) + "\n";
}

}  // namespace skytrack::tools::make_assets
