#pragma once
// An OpenGL 3.3 core context made by one backend (private to sim/render). Kept free of GL
// headers: Mesa's GL/osmesa.h pulls in GL/gl.h, which must not meet GL/glcorearb.h.
#include <memory>
#include <string>

namespace skytrack::sim::render::internal {

class GlContext {
 public:
  virtual ~GlContext() {
    if (Current() == this) Current() = nullptr;
  }
  // Makes this context current on the calling thread; cheap when it already is. Tracked here,
  // across backends, because OSMesa and EGL share Mesa's dispatch: making one current silently
  // replaces the other, which each library's own "current context" query does not see.
  void Activate() {
    if (Current() == this) return;
    if (Current() != nullptr) Current()->Release();
    MakeCurrent();
    Current() = this;
  }

 protected:
  virtual void MakeCurrent() = 0;
  // Unbinds this context from the calling thread (before another backend's is made current).
  virtual void Release() = 0;

 public:
  // Address of a GL function (core or extension) for this context; nullptr if unknown.
  virtual void* GetProcAddress(const char* name) = 0;

 private:
  static GlContext*& Current() {
    static thread_local GlContext* current = nullptr;
    return current;
  }
};

// Each throws std::runtime_error naming the backend and the reason when it cannot start.
std::unique_ptr<GlContext> MakeOsMesaContext(int width_px, int height_px);
std::unique_ptr<GlContext> MakeEglContext();

// Sets LP_NUM_THREADS (llvmpipe's rasteriser threads) to min(hardware threads, 8) unless the
// user has set it; call before the first context is made.
void ConfigureLlvmpipeThreads();

}  // namespace skytrack::sim::render::internal
