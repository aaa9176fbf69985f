#include "sim/assets/model.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "core/error.h"

namespace skytrack::sim::assets {
namespace {

Eigen::Matrix4d ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return e;
}

// assimp hands back the file's own axes; our meshes (and glTF by its spec) are y up, so the
// root gets R_x(+90 deg): file y (up) -> world z, file z -> world -y.
Eigen::Matrix4d YUpToZUp() {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return m;
}

Mesh ConvertMesh(const aiMesh& in) {
  Mesh out;
  out.material_index = static_cast<int>(in.mMaterialIndex);
  out.positions_N_m.reserve(in.mNumVertices);
  out.normals_N.reserve(in.mNumVertices);
  Vec3f lo = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
              std::numeric_limits<float>::max()};
  Vec3f hi = {-lo[0], -lo[1], -lo[2]};
  for (unsigned v = 0; v < in.mNumVertices; ++v) {
    const aiVector3D& p = in.mVertices[v];
    out.positions_N_m.push_back({p.x, p.y, p.z});
    const aiVector3D n = in.mNormals ? in.mNormals[v] : aiVector3D(0, 0, 1);
    out.normals_N.push_back({n.x, n.y, n.z});
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], out.positions_N_m.back()[k]);
      hi[k] = std::max(hi[k], out.positions_N_m.back()[k]);
    }
  }
  if (in.mNumVertices > 0) {
    out.bounds_min_N_m = lo;
    out.bounds_max_N_m = hi;
  }
  // Triangles only (aiProcess_Triangulate + SortByPType; points and lines are dropped).
  for (unsigned f = 0; f < in.mNumFaces; ++f) {
    const aiFace& face = in.mFaces[f];
    if (face.mNumIndices != 3) continue;
    out.indices.insert(out.indices.end(), {face.mIndices[0], face.mIndices[1], face.mIndices[2]});
  }
  return out;
}

Material ConvertMaterial(const aiMaterial& in) {
  Material out;
  aiString name;
  if (in.Get(AI_MATKEY_NAME, name) == AI_SUCCESS) out.name = name.C_Str();
  aiColor4D c;
  if (in.Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS ||
      in.Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS) {
    out.base_rgb = {c.r, c.g, c.b};
  }
  return out;
}

}  // namespace

int Model::FindNode(const std::string& name) const {
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return static_cast<int>(i);
  return -1;
}

int Model::FindMaterial(const std::string& name) const {
  for (size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == name) return static_cast<int>(i);
  return -1;
}

size_t Model::triangle_count() const {
  size_t n = 0;
  for (const Node& node : nodes)
    for (int m : node.meshes) n += meshes[m].triangle_count();
  return n;
}

ModelHandle LoadModel(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path, "mesh file not found (or not a regular file)");
  if (!std::ifstream(path).good()) throw InputError(path, "mesh file cannot be opened for reading");

  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_GenSmoothNormals | aiProcess_SortByPType |
                aiProcess_ValidateDataStructure);
  if (scene == nullptr || scene->mRootNode == nullptr ||
      (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0) {
    throw InputError(path, std::string("cannot read mesh file: ") + importer.GetErrorString());
  }

  auto model = std::make_shared<Model>();
  model->source_path = path;
  for (unsigned m = 0; m < scene->mNumMaterials; ++m)
    model->materials.push_back(ConvertMaterial(*scene->mMaterials[m]));
  for (unsigned m = 0; m < scene->mNumMeshes; ++m)
    model->meshes.push_back(ConvertMesh(*scene->mMeshes[m]));
  // Drop the unnamed default material assimp appends when no mesh uses it (glTF files get
  // one); named materials stay even when unused, since appearances address them by name.
  {
    std::vector<bool> used(model->materials.size(), false);
    for (const Mesh& mesh : model->meshes)
      if (mesh.material_index >= 0 && mesh.material_index < static_cast<int>(used.size()))
        used[mesh.material_index] = true;
    std::vector<int> remap(model->materials.size(), 0);
    std::vector<Material> kept;
    for (size_t i = 0; i < model->materials.size(); ++i) {
      const std::string& n = model->materials[i].name;
      if (!used[i] && (n.empty() || n == AI_DEFAULT_MATERIAL_NAME)) continue;
      remap[i] = static_cast<int>(kept.size());
      kept.push_back(model->materials[i]);
    }
    for (Mesh& mesh : model->meshes)
      if (mesh.material_index >= 0 && mesh.material_index < static_cast<int>(remap.size()))
        mesh.material_index = remap[mesh.material_index];
    model->materials = std::move(kept);
  }
  if (model->materials.empty()) model->materials.push_back(Material{"default", {0.8f, 0.8f, 0.8f}});
  for (Mesh& mesh : model->meshes)
    mesh.material_index = std::clamp(mesh.material_index, 0,
                                     static_cast<int>(model->materials.size()) - 1);

  // Pre-order walk so parents come before children.
  std::function<void(const aiNode*, int)> walk = [&](const aiNode* in, int parent) {
    Node node;
    node.name = in->mName.C_Str();
    node.parent = parent;
    node.X_PN = ToEigen(in->mTransformation);
    if (parent < 0) node.X_PN = YUpToZUp() * node.X_PN;
    for (unsigned k = 0; k < in->mNumMeshes; ++k) node.meshes.push_back(static_cast<int>(in->mMeshes[k]));
    model->nodes.push_back(std::move(node));
    const int self = static_cast<int>(model->nodes.size() - 1);
    for (unsigned c = 0; c < in->mNumChildren; ++c) walk(in->mChildren[c], self);
  };
  walk(scene->mRootNode, -1);
  if (model->triangle_count() == 0) throw InputError(path, "mesh file has no triangles");
  return model;
}

MeshLibrary::MeshLibrary(std::string base_dir) : base_dir_(std::move(base_dir)) {}

ModelHandle MeshLibrary::Get(const std::string& file) {
  std::filesystem::path p(file);
  if (p.is_relative() && !base_dir_.empty()) p = std::filesystem::path(base_dir_) / p;
  const std::string key = p.lexically_normal().string();
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = cache_.find(key);
  if (it != cache_.end()) return it->second;
  ModelHandle model = LoadModel(key);
  cache_.emplace(key, model);
  return model;
}

size_t MeshLibrary::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cache_.size();
}

}  // namespace skytrack::sim::assets
