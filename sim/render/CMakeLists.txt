# sim/render: the renderer interface (RenderScene -> colour + id buffers, silhouettes) and its
# OpenGL 3.3 core implementation with two context backends, OSMesa and EGL surfaceless.
# Depends on geometry (PinholeCamera), assets (models), core; libEGL (Debian, glvnd) linked,
# libOSMesa opened at run time (Mesa 25.1 dropped it; see README.md). GL functions are loaded
# through each backend's GetProcAddress, so libGL is not linked.
find_library(SKYTRACK_EGL_LIBRARY EGL REQUIRED)
find_path(SKYTRACK_GL_INCLUDE_DIR GL/glcorearb.h REQUIRED)
add_library(skytrack_render
  render_scene.cc
  renderer.cc
  gl_renderer.cc
  osmesa_context.cc
  egl_context.cc
)
target_include_directories(skytrack_render PUBLIC ${SKYTRACK_ROOT})
target_include_directories(skytrack_render SYSTEM PRIVATE ${SKYTRACK_GL_INCLUDE_DIR})
target_link_libraries(skytrack_render
  PUBLIC skytrack_core skytrack_geometry skytrack_assets Eigen3::Eigen
  PRIVATE ${SKYTRACK_EGL_LIBRARY} ${CMAKE_DL_LIBS} skytrack_warnings)
