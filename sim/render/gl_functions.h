#pragma once
// The OpenGL functions the renderer calls, loaded per context through the backend's
// GetProcAddress (private to sim/render). Loading by address rather than linking libGL keeps
// the two backends independent: libOSMesa and libGL/libEGL (glvnd) both export gl* symbols,
// and which one a linked call reaches would depend on link order and on which context is
// current.
#include <string>

#include <GL/glcorearb.h>

#include "sim/render/gl_context.h"

namespace skytrack::sim::render::internal {

#define SKYTRACK_GL_FUNCTIONS(X)                                           \
  X(PFNGLGETSTRINGPROC, GetString)                                         \
  X(PFNGLGETERRORPROC, GetError)                                           \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                     \
  X(PFNGLVIEWPORTPROC, Viewport)                                           \
  X(PFNGLSCISSORPROC, Scissor)                                             \
  X(PFNGLENABLEPROC, Enable)                                               \
  X(PFNGLDISABLEPROC, Disable)                                             \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                         \
  X(PFNGLDEPTHMASKPROC, DepthMask)                                         \
  X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                                 \
  X(PFNGLCLEARBUFFERFVPROC, ClearBufferfv)                                 \
  X(PFNGLCLEARBUFFERUIVPROC, ClearBufferuiv)                               \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                       \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                     \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                                       \
  X(PFNGLDRAWBUFFERSPROC, DrawBuffers)                                     \
  X(PFNGLFINISHPROC, Finish)                                               \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                             \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                             \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)             \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)               \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                       \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                           \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                           \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                     \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                     \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                       \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                       \
  X(PFNGLBUFFERDATAPROC, BufferData)                                       \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                 \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                             \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                             \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                       \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)             \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                     \
  X(PFNGLCREATESHADERPROC, CreateShader)                                   \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                   \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                 \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                     \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                           \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                   \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                 \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                   \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                     \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                   \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                         \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                       \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                 \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                       \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                           \
  X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)                           \
  X(PFNGLUNIFORM3FVPROC, Uniform3fv)                                       \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                         \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                         \
  X(PFNGLUNIFORM1UIPROC, Uniform1ui)                                       \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)

struct GlFunctions {
#define SKYTRACK_GL_DECLARE(type, name) type name = nullptr;
  SKYTRACK_GL_FUNCTIONS(SKYTRACK_GL_DECLARE)
#undef SKYTRACK_GL_DECLARE

  // Loads every function; returns the name of the first one missing, or "" when all loaded.
  std::string Load(GlContext* context) {
#define SKYTRACK_GL_LOAD(type, name)                                         \
  name = reinterpret_cast<type>(context->GetProcAddress("gl" #name));        \
  if (name == nullptr) return "gl" #name;
    SKYTRACK_GL_FUNCTIONS(SKYTRACK_GL_LOAD)
#undef SKYTRACK_GL_LOAD
    return "";
  }
};

}  // namespace skytrack::sim::render::internal
