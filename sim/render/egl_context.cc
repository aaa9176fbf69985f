// EGL surfaceless backend: EGL_PLATFORM_SURFACELESS_MESA display, a config-less OpenGL 3.3
// core context without any surface; the renderer draws into its own FBO. Mesa picks a GPU
// render node where one exists and falls back to its software rasteriser (llvmpipe) otherwise.
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstring>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>

#include "sim/render/gl_context.h"

namespace skytrack::sim::render::internal {
namespace {

std::string EglErrorName(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE: return "EGL_BAD_SURFACE";
    default: break;
  }
  std::ostringstream os;
  os << "0x" << std::hex << e;
  return os.str();
}

[[noreturn]] void Fail(const std::string& what) {
  throw std::runtime_error("renderer backend egl: " + what + " (" + EglErrorName(eglGetError()) + ")");
}

bool HasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

// The surfaceless display is one per process, initialised on first use and kept for the
// process's life (eglTerminate would unload Mesa's driver, to be loaded again by the next
// renderer; the OS reclaims it at exit).
std::mutex g_display_mutex;
EGLDisplay g_display = EGL_NO_DISPLAY;

EGLDisplay AcquireDisplay() {
  std::lock_guard<std::mutex> lock(g_display_mutex);
  if (g_display == EGL_NO_DISPLAY) {
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!HasExtension(client, "EGL_EXT_platform_base") ||
        !HasExtension(client, "EGL_MESA_platform_surfaceless"))
      throw std::runtime_error(
          "renderer backend egl: the EGL library lacks EGL_EXT_platform_base or "
          "EGL_MESA_platform_surfaceless (client extensions: " +
          std::string(client ? client : "none") + "); install Mesa's EGL (libegl-mesa0)");
    auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display == nullptr) Fail("eglGetPlatformDisplayEXT not found");
    EGLDisplay d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d == EGL_NO_DISPLAY) Fail("no surfaceless display");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(d, &major, &minor))
      Fail("eglInitialize failed on the surfaceless platform (no GPU render node and no "
           "software driver; needs libgl1-mesa-dri)");
    g_display = d;
  }
  return g_display;
}

class EglContext final : public GlContext {
 public:
  EglContext() {
    display_ = AcquireDisplay();
    try {
      const char* ext = eglQueryString(display_, EGL_EXTENSIONS);
      if (!HasExtension(ext, "EGL_KHR_surfaceless_context"))
        throw std::runtime_error("renderer backend egl: display lacks EGL_KHR_surfaceless_context");
      if (!eglBindAPI(EGL_OPENGL_API)) Fail("eglBindAPI(EGL_OPENGL_API) failed");
      // A config-less context where the display allows it, otherwise any desktop-GL config.
      EGLConfig config = EGL_NO_CONFIG_KHR;
      if (!HasExtension(ext, "EGL_KHR_no_config_context")) {
        const EGLint want[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
        EGLint n = 0;
        if (!eglChooseConfig(display_, want, &config, 1, &n) || n < 1)
          Fail("no EGL config with desktop OpenGL");
      }
      const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
      context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, attribs);
      if (context_ == EGL_NO_CONTEXT) Fail("eglCreateContext (OpenGL 3.3 core) failed");
    } catch (...) {
      if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
      throw;
    }
  }
  ~EglContext() override {
    if (eglGetCurrentContext() == context_)
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
  }

 protected:
  void MakeCurrent() override {
    eglBindAPI(EGL_OPENGL_API);
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      Fail("eglMakeCurrent without a surface failed");
  }

  void Release() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }

 public:
  void* GetProcAddress(const char* name) override {
    return reinterpret_cast<void*>(eglGetProcAddress(name));
  }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

}  // namespace

std::unique_ptr<GlContext> MakeEglContext() {
  ConfigureLlvmpipeThreads();
  return std::make_unique<EglContext>();
}

}  // namespace skytrack::sim::render::internal
