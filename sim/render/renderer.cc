#include "sim/render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "sim/render/gl_context.h"
#include "sim/render/gl_renderer.h"

namespace skytrack::sim::render {

std::string ToString(RenderBackend backend) {
  switch (backend) {
    case RenderBackend::kOsMesa: return "osmesa";
    case RenderBackend::kEgl: return "egl";
  }
  return "?";
}

std::optional<RenderBackend> ParseRenderBackend(const std::string& name) {
  for (RenderBackend b : {RenderBackend::kOsMesa, RenderBackend::kEgl})
    if (ToString(b) == name) return b;
  return std::nullopt;
}

Renderer::Renderer(RenderBackend backend, int width_px, int height_px)
    : backend_(backend), width_px_(width_px), height_px_(height_px) {}

namespace {

[[noreturn]] void Bad(const std::string& what) {
  throw std::invalid_argument("Renderer: " + what);
}

void CheckScene(const RenderScene& scene, int width_px, int height_px) {
  const auto& in = scene.camera.intrinsics();
  if (in.width_px != width_px || in.height_px != height_px)
    Bad("camera is " + std::to_string(in.width_px) + "x" + std::to_string(in.height_px) +
        " but the renderer is " + std::to_string(width_px) + "x" + std::to_string(height_px));
  if (!(scene.near_m > 0 && scene.near_m < scene.far_m && std::isfinite(scene.far_m)))
    Bad("need 0 < near_m < far_m, got near_m " + std::to_string(scene.near_m) + ", far_m " +
        std::to_string(scene.far_m));
  const Terrain& t = scene.terrain;
  if (t.nx < 2 || t.ny < 2 || t.heights_m.size() != static_cast<size_t>(t.nx) * t.ny ||
      !(t.spacing_x_m > 0) || !(t.spacing_y_m > 0))
    Bad("terrain needs nx, ny >= 2, nx*ny heights and positive spacing");
  for (size_t r = 0; r < scene.roads.size(); ++r)
    if (scene.roads[r].centre_m.size() < 2 || !(scene.roads[r].width_m > 0))
      Bad("road " + std::to_string(r) + " needs at least 2 centre points and a positive width");
  for (size_t i = 0; i < scene.items.size(); ++i) {
    const DrawItem& item = scene.items[i];
    const std::string where = "item " + std::to_string(i) + ": ";
    if (!item.model) Bad(where + "no model");
    if (item.X_WN.size() != item.model->nodes.size())
      Bad(where + std::to_string(item.X_WN.size()) + " node transforms for a model with " +
          std::to_string(item.model->nodes.size()) + " nodes (" + item.model->source_path + ")");
    if (!item.node_visible.empty() && item.node_visible.size() != item.model->nodes.size())
      Bad(where + "node_visible must be empty or one per node");
    if (!item.material_rgb.empty() && item.material_rgb.size() != item.model->materials.size())
      Bad(where + "material_rgb must be empty or one per material");
  }
}

}  // namespace

FrameBuffers Renderer::Render(const RenderScene& scene, Passes passes) {
  FrameBuffers out;
  Render(scene, passes, &out);
  return out;
}

void Renderer::Render(const RenderScene& scene, Passes passes, FrameBuffers* out) {
  if (out == nullptr) Bad("Render: out is null");
  CheckScene(scene, width_px_, height_px_);
  DoRender(scene, passes, out);
}

std::vector<EntityPixels> Renderer::RenderSilhouettes(const RenderScene& scene,
                                                      const std::vector<uint32_t>& entity_ids) {
  CheckScene(scene, width_px_, height_px_);
  return DoRenderSilhouettes(scene, entity_ids);
}

std::unique_ptr<Renderer> MakeRenderer(RenderBackend backend, int width_px, int height_px) {
  if (width_px < 1 || width_px > 8192 || height_px < 1 || height_px > 8192)
    throw std::invalid_argument("MakeRenderer: image size " + std::to_string(width_px) + "x" +
                                std::to_string(height_px) + " outside [1, 8192]");
  std::unique_ptr<internal::GlContext> context = backend == RenderBackend::kOsMesa
                                                     ? internal::MakeOsMesaContext(width_px, height_px)
                                                     : internal::MakeEglContext();
  return std::make_unique<internal::GlRenderer>(backend, width_px, height_px, std::move(context));
}

std::map<uint32_t, EntityPixels> CountIdPixels(const std::vector<uint32_t>& ids, int width_px,
                                               int height_px) {
  if (ids.size() != static_cast<size_t>(width_px) * height_px)
    throw std::invalid_argument("CountIdPixels: buffer size does not match the image size");
  struct Acc {
    int64_t n = 0;
    int x0, y0, x1, y1;
  };
  std::map<uint32_t, Acc> acc;
  for (int y = 0; y < height_px; ++y) {
    const uint32_t* row = ids.data() + static_cast<size_t>(y) * width_px;
    for (int x = 0; x < width_px; ++x) {
      if (row[x] == 0) continue;
      auto [it, fresh] = acc.try_emplace(row[x], Acc{0, x, y, x, y});
      Acc& a = it->second;
      ++a.n;
      a.x0 = std::min(a.x0, x);
      a.x1 = std::max(a.x1, x);
      a.y0 = std::min(a.y0, y);
      a.y1 = std::max(a.y1, y);
    }
  }
  std::map<uint32_t, EntityPixels> out;
  for (const auto& [id, a] : acc)
    out[id] = EntityPixels{id, a.n,
                           BoundingBox{double(a.x0), double(a.y0), double(a.x1 - a.x0 + 1),
                                       double(a.y1 - a.y0 + 1)}};
  return out;
}

namespace internal {

void ConfigureLlvmpipeThreads() {
  if (std::getenv("LP_NUM_THREADS") != nullptr) return;
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  setenv("LP_NUM_THREADS", std::to_string(std::min(hw, 8u)).c_str(), 0);
}

}  // namespace internal
}  // namespace skytrack::sim::render
