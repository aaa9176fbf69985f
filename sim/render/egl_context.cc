// EGL surfaceless backend: EGL_PLATFORM_SURFACELESS_MESA display, a config-less OpenGL 3.3
// core context without any surface; the renderer draws into its own FBO. Mesa picks a GPU
// render node where one exists and falls back to its software rasteriser (llvmpipe) otherwise.
// Where the surfaceless platform is missing (NVIDIA's EGL), the device platform
// (EGL_EXT_platform_device) is tried next.
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdlib>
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

// The surfaceless platform (Mesa: a GPU render node, else llvmpipe).
EGLDisplay SurfacelessDisplay(PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display,
                              const char* client, std::string* why) {
  if (!HasExtension(client, "EGL_MESA_platform_surfaceless")) {
    *why = "surfaceless: EGL_MESA_platform_surfaceless not offered";
    return EGL_NO_DISPLAY;
  }
  EGLDisplay d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (d == EGL_NO_DISPLAY || !eglInitialize(d, &major, &minor)) {
    *why = "surfaceless: eglInitialize failed (" + EglErrorName(eglGetError()) +
           "; no GPU render node and no software driver, needs libgl1-mesa-dri)";
    return EGL_NO_DISPLAY;
  }
  return d;
}

// The device platform (EGL_EXT_platform_device), the usual headless route on NVIDIA's driver:
// the first hardware device that initialises, else a software one.
EGLDisplay DeviceDisplay(PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display, const char* client,
                         std::string* why) {
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_device_string =
      reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (!HasExtension(client, "EGL_EXT_platform_device") || query_devices == nullptr ||
      query_device_string == nullptr) {
    *why = "device: EGL_EXT_platform_device / eglQueryDevicesEXT not offered";
    return EGL_NO_DISPLAY;
  }
  EGLDeviceEXT devices[16];
  EGLint n = 0;
  if (!query_devices(16, devices, &n) || n == 0) {
    *why = "device: no EGL devices";
    return EGL_NO_DISPLAY;
  }
  for (bool software : {false, true}) {
    for (EGLint k = 0; k < n; ++k) {
      const bool is_software = HasExtension(query_device_string(devices[k], EGL_EXTENSIONS),
                                            "EGL_MESA_device_software");
      if (is_software != software) continue;
      EGLDisplay d = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[k], nullptr);
      EGLint major = 0, minor = 0;
      if (d != EGL_NO_DISPLAY && eglInitialize(d, &major, &minor)) return d;
    }
  }
  *why = "device: no device display initialised (" + EglErrorName(eglGetError()) + ")";
  return EGL_NO_DISPLAY;
}

EGLDisplay AcquireDisplay() {
  std::lock_guard<std::mutex> lock(g_display_mutex);
  if (g_display == EGL_NO_DISPLAY) {
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!HasExtension(client, "EGL_EXT_platform_base") || get_platform_display == nullptr)
      throw std::runtime_error(
          "renderer backend egl: the EGL library lacks EGL_EXT_platform_base (client "
          "extensions: " + std::string(client ? client : "none") +
          "); install Mesa's EGL (libegl-mesa0)");
    // SKYTRACK_EGL_PLATFORM=surfaceless|device picks one platform; by default surfaceless is
    // tried first, then device.
    const char* env = std::getenv("SKYTRACK_EGL_PLATFORM");
    const std::string want = env ? env : "";
    if (!want.empty() && want != "surfaceless" && want != "device")
      throw std::runtime_error("renderer backend egl: SKYTRACK_EGL_PLATFORM='" + want +
                               "': must be 'surfaceless' or 'device'");
    std::string why_surfaceless, why_device;
    EGLDisplay d = EGL_NO_DISPLAY;
    if (want != "device") d = SurfacelessDisplay(get_platform_display, client, &why_surfaceless);
    if (d == EGL_NO_DISPLAY && want != "surfaceless")
      d = DeviceDisplay(get_platform_display, client, &why_device);
    if (d == EGL_NO_DISPLAY) {
      std::string why = why_surfaceless;
      if (!why_device.empty()) why += (why.empty() ? "" : "; ") + why_device;
      throw std::runtime_error("renderer backend egl: no headless EGL display: " + why);
    }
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
