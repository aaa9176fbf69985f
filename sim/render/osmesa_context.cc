// OSMesa backend: an offscreen OpenGL 3.3 core context on Mesa's software rasteriser.
// Mesa 25.1 removed OSMesa; on such systems this backend fails to start (the library is gone)
// and the EGL surfaceless backend takes its place (README.md).
#include <GL/osmesa.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "sim/render/gl_context.h"

namespace skytrack::sim::render::internal {
namespace {

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext(int width_px, int height_px) : width_(width_px), height_(height_px) {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA,
                           OSMESA_DEPTH_BITS, 0,
                           OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3,
                           0};
    context_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (context_ == nullptr)
      throw std::runtime_error(
          "renderer backend osmesa: OSMesaCreateContextAttribs could not make an OpenGL 3.3 core "
          "profile context (Mesa's OSMesa needs a gallium driver such as llvmpipe)");
    // The default framebuffer is never drawn to (we render into an FBO) but OSMesa needs one.
    buffer_.assign(static_cast<size_t>(width_) * height_ * 4, 0);
  }
  ~OsMesaContext() override { OSMesaDestroyContext(context_); }

  void MakeCurrent() override {
    if (!OSMesaMakeCurrent(context_, buffer_.data(), 0x1401 /* GL_UNSIGNED_BYTE */, width_, height_))
      throw std::runtime_error("renderer backend osmesa: OSMesaMakeCurrent failed");
  }

  void Release() override { OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0); }

  void* GetProcAddress(const char* name) override {
    return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
  }

 private:
  int width_, height_;
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> MakeOsMesaContext(int width_px, int height_px) {
  ConfigureLlvmpipeThreads();
  return std::make_unique<OsMesaContext>(width_px, height_px);
}

}  // namespace skytrack::sim::render::internal
