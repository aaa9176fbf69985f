#pragma once
// The OpenGL 3.3 core renderer shared by both backends (private to sim/render): the backend
// only supplies the context (GlContext); everything drawn is the same code.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sim/render/gl_context.h"
#include "sim/render/gl_functions.h"
#include "sim/render/renderer.h"

namespace skytrack::sim::render::internal {

class GlRenderer final : public Renderer {
 public:
  // Takes a context that has not been made current yet; compiles the shaders and makes the
  // framebuffer. Throws std::runtime_error (naming the backend) on any GL failure.
  GlRenderer(RenderBackend backend, int width_px, int height_px, std::unique_ptr<GlContext> context);
  ~GlRenderer() override;

  std::string description() const override { return description_; }

 protected:
  void DoRender(const RenderScene& scene, Passes passes, FrameBuffers* out) override;
  std::vector<EntityPixels> DoRenderSilhouettes(const RenderScene& scene,
                                                const std::vector<uint32_t>& ids) override;

 private:
  struct GpuMesh {
    GLuint vao = 0, vbo = 0, ebo = 0;
    GLsizei index_count = 0;
  };
  struct GpuModel {
    assets::ModelHandle model;  // kept alive so its address is not reused while cached
    std::vector<GpuMesh> meshes;
  };
  struct Program {
    GLuint id = 0;
    GLint mvp = -1, model = -1, normal = -1, rgb = -1, entity = -1, sun_dir = -1,
          sun = -1, ambient = -1;
  };

  [[noreturn]] void Fail(const std::string& what) const;
  void CheckGl(const char* where) const;
  Program MakeProgram(const char* vertex, const std::string& fragment);
  void UseProgram(const Program& program, const RenderScene& scene);
  GpuMesh Upload(const std::vector<float>& interleaved, const std::vector<uint32_t>& indices);
  void Free(GpuMesh* mesh);
  const GpuModel& ModelOnGpu(const assets::ModelHandle& model);
  void UpdateGround(const RenderScene& scene);
  // Draws the terrain and roads (if `ground`) and the items (only those with `only_entity` if
  // non-zero), shaded or ids only.
  void DrawScene(const RenderScene& scene, bool colour, bool ground, uint32_t only_entity);
  void DrawOne(const DrawItem& item, const Program& program, const Eigen::Matrix4d& PV);

  std::unique_ptr<GlContext> context_;
  GlFunctions gl_;
  std::string description_;
  GLuint fbo_ = 0, colour_rb_ = 0, id_rb_ = 0, depth_rb_ = 0;
  Program shaded_[4];  // one per GroundTexture (kNone for models)
  Program ids_only_;
  std::map<const assets::Model*, GpuModel> models_;
  // Ground geometry, rebuilt only when the scene's terrain or roads change.
  Terrain terrain_cached_;
  std::vector<Road> roads_cached_;
  bool ground_valid_ = false;
  GpuMesh terrain_mesh_, roads_mesh_;
  std::vector<size_t> road_quads_;  // quads of each road in roads_mesh_, in order
  std::vector<uint8_t> rgba_scratch_;
  std::vector<uint32_t> id_scratch_;
  std::vector<uint32_t> row_scratch_;
};

}  // namespace skytrack::sim::render::internal
