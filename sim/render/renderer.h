#pragma once
// The renderer interface: draws a RenderScene into a colour image and an entity-id image, and
// draws single entities unoccluded for their full silhouettes (truth's "full box").
//
// Backends (RenderBackend): OSMesa (default, offscreen, Mesa's llvmpipe) and EGL surfaceless
// (EGL_PLATFORM_SURFACELESS_MESA; reaches a GPU where one exists, llvmpipe otherwise). Both run
// the same OpenGL 3.3 core code and give the same id buffers.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/types.h"
#include "sim/render/render_scene.h"

namespace skytrack::sim::render {

struct FrameBuffers {
  int width_px = 0, height_px = 0;
  std::vector<uint8_t> rgb;    // width*height*3, sRGB-encoded 8-bit, top row first; empty in
                               // Passes::kIdsOnly
  std::vector<uint32_t> ids;   // width*height, entity id per pixel (0 = none), top row first
};

// Pixels of one entity: count and tight box. box is in pixels (x,y top-left, w,h; integral
// values, pixel (i,j) counted as [i,i+1) x [j,j+1)); all zero when pixel_count == 0.
struct EntityPixels {
  uint32_t entity_id = 0;
  int64_t pixel_count = 0;
  BoundingBox box;
};

enum class Passes { kColourAndIds, kIdsOnly };

enum class RenderBackend { kOsMesa, kEgl };
std::string ToString(RenderBackend backend);                          // "osmesa", "egl"
std::optional<RenderBackend> ParseRenderBackend(const std::string& name);

class Renderer {
 public:
  virtual ~Renderer() = default;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }
  RenderBackend backend() const { return backend_; }
  // GL_RENDERER and GL_VERSION of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 ...".
  virtual std::string description() const = 0;

  // Colour pass (Lambert sun + ambient, sky clear colour, depth test) and id pass (entity ids;
  // occluders and terrain write 0 but still occlude). Checks the scene (camera size equals the
  // renderer's, clip planes, every item's model and array sizes; throws std::invalid_argument).
  FrameBuffers Render(const RenderScene& scene, Passes passes = Passes::kColourAndIds);
  // The same, into `out`, reusing its storage (no per-frame allocation: on this kind of
  // machine fresh multi-megabyte buffers cost more in page faults than drawing the frame).
  void Render(const RenderScene& scene, Passes passes, FrameBuffers* out);

  // For each id in entity_ids (in that order): the items with that entity_id drawn alone,
  // unoccluded, counted in the image. An id with no items, or out of view, gives pixel_count 0.
  std::vector<EntityPixels> RenderSilhouettes(const RenderScene& scene,
                                              const std::vector<uint32_t>& entity_ids);

 protected:
  Renderer(RenderBackend backend, int width_px, int height_px);
  // Fills *out (resized to this renderer's size; rgb cleared in kIdsOnly).
  virtual void DoRender(const RenderScene& scene, Passes passes, FrameBuffers* out) = 0;
  virtual std::vector<EntityPixels> DoRenderSilhouettes(const RenderScene& scene,
                                                        const std::vector<uint32_t>& ids) = 0;

 private:
  RenderBackend backend_;
  int width_px_, height_px_;
};

// A renderer of width_px x height_px (each in [1, 8192]) on the given backend. Throws
// std::runtime_error saying which backend could not start and why (no libOSMesa, no OSMesa core-profile
// context, no EGL display/device, ...). If LP_NUM_THREADS is unset, sets it (for llvmpipe) to
// the number of hardware threads, at most 8, before the first context is made. Destroy
// renderers before exit, not from a static's destructor (Mesa's exit handlers run first).
std::unique_ptr<Renderer> MakeRenderer(RenderBackend backend, int width_px, int height_px);

// Pixel count and tight box of every non-zero id in an id buffer (visible boxes), by id.
std::map<uint32_t, EntityPixels> CountIdPixels(const std::vector<uint32_t>& ids, int width_px,
                                               int height_px);

}  // namespace skytrack::sim::render
