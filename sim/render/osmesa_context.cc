// OSMesa backend: an offscreen OpenGL 3.3 core context on Mesa's software rasteriser.
//
// libOSMesa is opened at run time (dlopen), not linked: Mesa 25.1 removed OSMesa, and a
// program linked against it would not even start there. Without the library this backend
// fails with a clear error and the EGL surfaceless backend takes its place (README.md). The
// few entry points and constants used are declared here (they are OSMesa's stable ABI, see
// Mesa's include/GL/osmesa.h), so the build needs no OSMesa header either.
#include <dlfcn.h>

#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/render/gl_context.h"

namespace skytrack::sim::render::internal {
namespace {

// From GL/osmesa.h (Mesa 22.3).
constexpr int kOsMesaFormat = 0x22, kOsMesaRgba = 0x1908 /* GL_RGBA */, kOsMesaDepthBits = 0x30,
              kOsMesaStencilBits = 0x31, kOsMesaAccumBits = 0x32, kOsMesaProfile = 0x33,
              kOsMesaCoreProfile = 0x34, kOsMesaContextMajorVersion = 0x36,
              kOsMesaContextMinorVersion = 0x37;
constexpr unsigned kGlUnsignedByte = 0x1401;
using OsMesaContextHandle = void*;

struct OsMesaApi {
  OsMesaContextHandle (*CreateContextAttribs)(const int*, OsMesaContextHandle) = nullptr;
  void (*DestroyContext)(OsMesaContextHandle) = nullptr;
  unsigned char (*MakeCurrent)(OsMesaContextHandle, void*, unsigned, int, int) = nullptr;
  void* (*GetProcAddress)(const char*) = nullptr;
};

// Opens libOSMesa once per process; throws (every time) if it cannot.
const OsMesaApi& Api() {
  static std::once_flag once;
  static OsMesaApi api;
  static std::string error;
  std::call_once(once, [] {
    void* lib = nullptr;
    std::string tried;
    for (const char* name : {"libOSMesa.so.8", "libOSMesa.so"}) {
      lib = dlopen(name, RTLD_NOW | RTLD_LOCAL);
      if (lib != nullptr) break;
      const char* why = dlerror();
      tried += std::string(tried.empty() ? "" : "; ") + (why ? why : name);
    }
    if (lib == nullptr) {
      error = "cannot load libOSMesa (" + tried +
              "); Mesa 25.1 and later no longer ship OSMesa: use the egl backend";
      return;
    }
    api.CreateContextAttribs = reinterpret_cast<decltype(api.CreateContextAttribs)>(
        dlsym(lib, "OSMesaCreateContextAttribs"));
    api.DestroyContext = reinterpret_cast<decltype(api.DestroyContext)>(dlsym(lib, "OSMesaDestroyContext"));
    api.MakeCurrent = reinterpret_cast<decltype(api.MakeCurrent)>(dlsym(lib, "OSMesaMakeCurrent"));
    api.GetProcAddress = reinterpret_cast<decltype(api.GetProcAddress)>(dlsym(lib, "OSMesaGetProcAddress"));
    if (!api.CreateContextAttribs || !api.DestroyContext || !api.MakeCurrent || !api.GetProcAddress)
      error = "libOSMesa lacks OSMesaCreateContextAttribs/MakeCurrent/GetProcAddress (too old)";
  });
  if (!error.empty()) throw std::runtime_error("renderer backend osmesa: " + error);
  return api;
}

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext(int width_px, int height_px) : api_(Api()), width_(width_px), height_(height_px) {
    const int attribs[] = {kOsMesaFormat, kOsMesaRgba,
                           kOsMesaDepthBits, 0,
                           kOsMesaStencilBits, 0,
                           kOsMesaAccumBits, 0,
                           kOsMesaProfile, kOsMesaCoreProfile,
                           kOsMesaContextMajorVersion, 3,
                           kOsMesaContextMinorVersion, 3,
                           0};
    context_ = api_.CreateContextAttribs(attribs, nullptr);
    if (context_ == nullptr)
      throw std::runtime_error(
          "renderer backend osmesa: OSMesaCreateContextAttribs could not make an OpenGL 3.3 core "
          "profile context (Mesa's OSMesa needs a gallium driver such as llvmpipe)");
    // The default framebuffer is never drawn to (we render into an FBO) but OSMesa needs one.
    buffer_.assign(static_cast<size_t>(width_) * height_ * 4, 0);
  }
  ~OsMesaContext() override { api_.DestroyContext(context_); }

  void* GetProcAddress(const char* name) override { return api_.GetProcAddress(name); }

 protected:
  void MakeCurrent() override {
    if (!api_.MakeCurrent(context_, buffer_.data(), kGlUnsignedByte, width_, height_))
      throw std::runtime_error("renderer backend osmesa: OSMesaMakeCurrent failed");
  }
  void Release() override { api_.MakeCurrent(nullptr, nullptr, 0, 0, 0); }

 private:
  const OsMesaApi& api_;
  int width_, height_;
  OsMesaContextHandle context_ = nullptr;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> MakeOsMesaContext(int width_px, int height_px) {
  ConfigureLlvmpipeThreads();
  return std::make_unique<OsMesaContext>(width_px, height_px);
}

}  // namespace skytrack::sim::render::internal
