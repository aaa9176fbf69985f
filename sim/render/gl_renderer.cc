#include "sim/render/gl_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

namespace skytrack::sim::render::internal {
namespace {

// Shared vertex stage: clip position from P*V*X_WN (composed in double on the CPU), world
// position and normal for lighting and the procedural ground texture.
const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
uniform mat4 u_mvp;
uniform mat4 u_model;
uniform mat3 u_normal;
out vec3 v_pos_W;
out vec3 v_nrm_W;
void main() {
  gl_Position = u_mvp * vec4(a_pos, 1.0);
  v_pos_W = (u_model * vec4(a_pos, 1.0)).xyz;
  v_nrm_W = u_normal * a_nrm;
}
)";

// Colour and id in one pass (two colour attachments, one depth test): Lambert sun + ambient on
// linear albedo, sRGB-encoded output; the id attachment gets the entity id (0 for ground and
// occluders). Ground textures are value noise over the world position, with the finest octave
// faded out where a pixel covers more than its cell (fwidth) to avoid shimmer.
// Compiled once per GroundTexture with TEXTURE defined (0 none .. 3 asphalt): llvmpipe runs
// every branch of a uniform `if` under a lane mask, so a run-time switch would make every
// pixel pay for every texture.
const char* kShadedFragmentShader = R"(
in vec3 v_pos_W;
in vec3 v_nrm_W;
uniform vec3 u_rgb;
uniform uint u_entity;
uniform vec3 u_sun_dir;
uniform float u_sun;
uniform float u_ambient;
layout(location = 0) out vec4 o_rgb;
layout(location = 1) out uint o_id;

float Hash(vec2 p) {
  p = fract(p * vec2(0.1031, 0.1030));
  p += dot(p, p.yx + 33.33);
  return fract((p.x + p.y) * p.x);
}
float Noise(vec2 p) {
  vec2 i = floor(p);
  vec2 f = fract(p);
  vec2 u = f * f * (3.0 - 2.0 * f);
  return mix(mix(Hash(i), Hash(i + vec2(1.0, 0.0)), u.x),
             mix(Hash(i + vec2(0.0, 1.0)), Hash(i + vec2(1.0, 1.0)), u.x), u.y);
}
// An octave of noise at `freq` cycles per metre, faded out as it falls below a pixel. Each
// octave's lattice is rotated by an angle tied to its frequency so the cells of value noise do
// not line up into a visible grid.
float Octave(vec2 xy, float freq) {
  float footprint = length(fwidth(xy)) * freq;
  float a = 1.7 * log2(freq + 1.0) + 0.6;
  mat2 R = mat2(cos(a), sin(a), -sin(a), cos(a));
  return mix(Noise(R * xy * freq), 0.5, clamp(footprint * 1.5 - 0.5, 0.0, 1.0));
}
vec3 Albedo() {
  vec2 xy = v_pos_W.xy;
#if TEXTURE == 1  // grass: meadow patches, tufts, dry areas
    float big = Octave(xy, 0.03);
    float v = 0.4 * big + 0.35 * Octave(xy, 0.3) + 0.25 * Octave(xy, 2.0);
    vec3 dry = u_rgb * vec3(1.4, 1.15, 0.6);
    return mix(u_rgb, dry, smoothstep(0.45, 0.8, big)) * (0.45 + 1.1 * v);
#elif TEXTURE == 2  // dirt: clods and stones
    float v = 0.4 * Octave(xy, 0.08) + 0.35 * Octave(xy, 0.9) + 0.25 * Octave(xy, 4.0);
    return u_rgb * (0.65 + 0.7 * v);
#elif TEXTURE == 3  // asphalt: fine grain, faint patching
    float v = 0.5 * Octave(xy, 0.1) + 0.5 * Octave(xy, 3.0);
    return u_rgb * (0.85 + 0.3 * v);
#else
  return u_rgb;
#endif
}
void main() {
  vec3 n = normalize(v_nrm_W);
  if (!gl_FrontFacing) n = -n;
  float lambert = max(dot(n, u_sun_dir), 0.0);
  vec3 c = Albedo() * (u_ambient + u_sun * lambert);
  o_rgb = vec4(pow(clamp(c, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0);
  o_id = u_entity;
}
)";

// Ids only (no shading): for --no-images frames and for silhouettes.
const char* kIdFragmentShader = R"(#version 330 core
uniform uint u_entity;
layout(location = 1) out uint o_id;
void main() { o_id = u_entity; }
)";

std::array<float, 16> ToGl(const Eigen::Matrix4d& m) {
  std::array<float, 16> out;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) out[c * 4 + r] = static_cast<float>(m(r, c));
  return out;
}

std::array<float, 9> ToGl3(const Eigen::Matrix3d& m) {
  std::array<float, 9> out;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) out[c * 3 + r] = static_cast<float>(m(r, c));
  return out;
}

float SrgbEncode(float linear) {
  return std::pow(std::clamp(linear, 0.0f, 1.0f), 1.0f / 2.2f);
}

constexpr double kRoadLift_m = 0.05;  // roads float this far above the terrain

}  // namespace

GlRenderer::GlRenderer(RenderBackend backend, int width_px, int height_px,
                       std::unique_ptr<GlContext> context)
    : Renderer(backend, width_px, height_px), context_(std::move(context)) {
  context_->Activate();
  const std::string missing = gl_.Load(context_.get());
  if (!missing.empty()) Fail("OpenGL function " + missing + " not available");
  description_ = std::string(reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER))) + " | " +
                 reinterpret_cast<const char*>(gl_.GetString(GL_VERSION));
  GLint major = 0, minor = 0;
  gl_.GetIntegerv(GL_MAJOR_VERSION, &major);
  gl_.GetIntegerv(GL_MINOR_VERSION, &minor);
  if (major * 10 + minor < 33) Fail("needs OpenGL 3.3, got " + description_);

  // Offscreen framebuffer: RGBA8 colour, R32UI ids, 24-bit depth.
  gl_.GenFramebuffers(1, &fbo_);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  auto attach = [&](GLuint* rb, GLenum format, GLenum attachment) {
    gl_.GenRenderbuffers(1, rb);
    gl_.BindRenderbuffer(GL_RENDERBUFFER, *rb);
    gl_.RenderbufferStorage(GL_RENDERBUFFER, format, width_px, height_px);
    gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, *rb);
  };
  attach(&colour_rb_, GL_RGBA8, GL_COLOR_ATTACHMENT0);
  attach(&id_rb_, GL_R32UI, GL_COLOR_ATTACHMENT1);
  attach(&depth_rb_, GL_DEPTH_COMPONENT24, GL_DEPTH_ATTACHMENT);
  const GLenum status = gl_.CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    Fail("framebuffer incomplete (status 0x" + std::to_string(status) + ")");

  for (int t = 0; t < 4; ++t)
    shaded_[t] = MakeProgram(kVertexShader, "#version 330 core\n#define TEXTURE " + std::to_string(t) +
                                                "\n" + kShadedFragmentShader);
  ids_only_ = MakeProgram(kVertexShader, kIdFragmentShader);
  gl_.Enable(GL_DEPTH_TEST);
  gl_.DepthFunc(GL_LESS);
  gl_.Viewport(0, 0, width_px, height_px);
  CheckGl("setup");
}

GlRenderer::~GlRenderer() {
  // GL objects go before the context does (context_ is destroyed after this body).
  context_->Activate();
  for (auto& [key, gpu] : models_)
    for (GpuMesh& m : gpu.meshes) Free(&m);
  Free(&terrain_mesh_);
  Free(&roads_mesh_);
  for (const Program& p : shaded_) gl_.DeleteProgram(p.id);
  gl_.DeleteProgram(ids_only_.id);
  GLuint rbs[] = {colour_rb_, id_rb_, depth_rb_};
  gl_.DeleteRenderbuffers(3, rbs);
  gl_.DeleteFramebuffers(1, &fbo_);
}

void GlRenderer::Fail(const std::string& what) const {
  throw std::runtime_error("renderer backend " + ToString(backend()) + ": " + what);
}

void GlRenderer::CheckGl(const char* where) const {
  const GLenum e = gl_.GetError();
  if (e != GL_NO_ERROR) Fail(std::string("OpenGL error 0x") + std::to_string(e) + " in " + where);
}

GlRenderer::Program GlRenderer::MakeProgram(const char* vertex, const std::string& fragment_source) {
  const char* fragment = fragment_source.c_str();
  auto compile = [&](GLenum type, const char* source) {
    const GLuint s = gl_.CreateShader(type);
    gl_.ShaderSource(s, 1, &source, nullptr);
    gl_.CompileShader(s);
    GLint ok = 0;
    gl_.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048] = {0};
      gl_.GetShaderInfoLog(s, sizeof(log), nullptr, log);
      Fail(std::string("shader compile failed: ") + log);
    }
    return s;
  };
  const GLuint vs = compile(GL_VERTEX_SHADER, vertex), fs = compile(GL_FRAGMENT_SHADER, fragment);
  Program p;
  p.id = gl_.CreateProgram();
  gl_.AttachShader(p.id, vs);
  gl_.AttachShader(p.id, fs);
  gl_.LinkProgram(p.id);
  gl_.DeleteShader(vs);
  gl_.DeleteShader(fs);
  GLint ok = 0;
  gl_.GetProgramiv(p.id, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    gl_.GetProgramInfoLog(p.id, sizeof(log), nullptr, log);
    Fail(std::string("shader link failed: ") + log);
  }
  p.mvp = gl_.GetUniformLocation(p.id, "u_mvp");
  p.model = gl_.GetUniformLocation(p.id, "u_model");
  p.normal = gl_.GetUniformLocation(p.id, "u_normal");
  p.rgb = gl_.GetUniformLocation(p.id, "u_rgb");
  p.entity = gl_.GetUniformLocation(p.id, "u_entity");
  p.sun_dir = gl_.GetUniformLocation(p.id, "u_sun_dir");
  p.sun = gl_.GetUniformLocation(p.id, "u_sun");
  p.ambient = gl_.GetUniformLocation(p.id, "u_ambient");
  return p;
}

GlRenderer::GpuMesh GlRenderer::Upload(const std::vector<float>& interleaved,
                                       const std::vector<uint32_t>& indices) {
  GpuMesh m;
  gl_.GenVertexArrays(1, &m.vao);
  gl_.BindVertexArray(m.vao);
  gl_.GenBuffers(1, &m.vbo);
  gl_.BindBuffer(GL_ARRAY_BUFFER, m.vbo);
  gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(interleaved.size() * sizeof(float)),
                 interleaved.data(), GL_STATIC_DRAW);
  gl_.GenBuffers(1, &m.ebo);
  gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ebo);
  gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(uint32_t)),
                 indices.data(), GL_STATIC_DRAW);
  // Interleaved position (xyz) and normal (xyz), floats.
  gl_.EnableVertexAttribArray(0);
  gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  gl_.EnableVertexAttribArray(1);
  gl_.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                          reinterpret_cast<const void*>(3 * sizeof(float)));
  gl_.BindVertexArray(0);
  m.index_count = static_cast<GLsizei>(indices.size());
  return m;
}

void GlRenderer::Free(GpuMesh* m) {
  if (m->vao) gl_.DeleteVertexArrays(1, &m->vao);
  if (m->vbo) gl_.DeleteBuffers(1, &m->vbo);
  if (m->ebo) gl_.DeleteBuffers(1, &m->ebo);
  *m = GpuMesh{};
}

const GlRenderer::GpuModel& GlRenderer::ModelOnGpu(const assets::ModelHandle& model) {
  auto it = models_.find(model.get());
  if (it != models_.end()) return it->second;
  GpuModel gpu;
  gpu.model = model;
  for (const assets::Mesh& mesh : model->meshes) {
    std::vector<float> v;
    v.reserve(mesh.positions_N_m.size() * 6);
    for (size_t i = 0; i < mesh.positions_N_m.size(); ++i) {
      v.insert(v.end(), mesh.positions_N_m[i].begin(), mesh.positions_N_m[i].end());
      v.insert(v.end(), mesh.normals_N[i].begin(), mesh.normals_N[i].end());
    }
    gpu.meshes.push_back(Upload(v, mesh.indices));
  }
  CheckGl("mesh upload");
  return models_.emplace(model.get(), std::move(gpu)).first->second;
}

void GlRenderer::UpdateGround(const RenderScene& scene) {
  if (ground_valid_ && scene.terrain == terrain_cached_ && scene.roads == roads_cached_) return;
  const Terrain& t = scene.terrain;
  Free(&terrain_mesh_);
  Free(&roads_mesh_);
  // Terrain grid: normals from central differences of the heights.
  {
    std::vector<float> v;
    std::vector<uint32_t> idx;
    v.reserve(static_cast<size_t>(t.nx) * t.ny * 6);
    auto h = [&](int i, int j) {
      i = std::clamp(i, 0, t.nx - 1);
      j = std::clamp(j, 0, t.ny - 1);
      return static_cast<double>(t.heights_m[static_cast<size_t>(j) * t.nx + i]);
    };
    for (int j = 0; j < t.ny; ++j) {
      for (int i = 0; i < t.nx; ++i) {
        const double dzdx = (h(i + 1, j) - h(i - 1, j)) / (((i + 1 < t.nx) + (i > 0)) * t.spacing_x_m);
        const double dzdy = (h(i, j + 1) - h(i, j - 1)) / (((j + 1 < t.ny) + (j > 0)) * t.spacing_y_m);
        const Eigen::Vector3d n = Eigen::Vector3d(-dzdx, -dzdy, 1).normalized();
        v.insert(v.end(), {static_cast<float>(t.x0_m + i * t.spacing_x_m),
                           static_cast<float>(t.y0_m + j * t.spacing_y_m), static_cast<float>(h(i, j)),
                           static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())});
      }
    }
    for (int j = 0; j + 1 < t.ny; ++j) {
      for (int i = 0; i + 1 < t.nx; ++i) {
        const uint32_t a = j * t.nx + i, b = a + 1, c = a + t.nx, d = c + 1;
        idx.insert(idx.end(), {a, b, d, a, d, c});  // split along (i,j)-(i+1,j+1)
      }
    }
    terrain_mesh_ = Upload(v, idx);
  }
  // Roads: quads along each centre line, subdivided so they follow the terrain, with mitred
  // joints (the offset direction at an interior point bisects the two segments).
  {
    std::vector<float> v;
    std::vector<uint32_t> idx;
    const double step_m = std::max(0.5, 0.5 * std::min(t.spacing_x_m, t.spacing_y_m));
    road_quads_.clear();
    for (const Road& road : scene.roads) {
      const auto& c = road.centre_m;
      std::vector<Eigen::Vector2d> pts, offs;
      for (size_t k = 0; k + 1 < c.size(); ++k) {
        const Eigen::Vector2d a(c[k][0], c[k][1]), b(c[k + 1][0], c[k + 1][1]);
        const double len = (b - a).norm();
        if (len <= 0) continue;
        const int pieces = std::max(1, static_cast<int>(std::ceil(len / step_m)));
        const Eigen::Vector2d left = Eigen::Vector2d(-(b - a).y(), (b - a).x()) / len;
        for (int s = (pts.empty() ? 0 : 1); s <= pieces; ++s) {
          pts.push_back(a + (b - a) * (static_cast<double>(s) / pieces));
          offs.push_back(left);
        }
        // Mitre at the joint with the previous segment.
        if (pts.size() > static_cast<size_t>(pieces) + 1) {
          const size_t joint = pts.size() - pieces - 1;
          Eigen::Vector2d m = offs[joint - 1] + left;
          const double cosine = m.norm() / 2;
          if (m.norm() > 1e-9) offs[joint] = m.normalized() / std::max(cosine, 0.3);
        }
      }
      for (size_t k = 0; k < pts.size(); ++k) {
        for (double side : {1.0, -1.0}) {
          const Eigen::Vector2d p = pts[k] + offs[k] * (side * road.width_m / 2);
          v.insert(v.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()),
                             static_cast<float>(t.HeightAt_m(p.x(), p.y()) + kRoadLift_m), 0, 0, 1});
        }
        if (k > 0) {
          const uint32_t base = static_cast<uint32_t>(v.size() / 6) - 4;
          idx.insert(idx.end(), {base, base + 1, base + 3, base, base + 3, base + 2});
        }
      }
      road_quads_.push_back(pts.empty() ? 0 : pts.size() - 1);
    }
    if (!idx.empty()) roads_mesh_ = Upload(v, idx);
  }
  terrain_cached_ = scene.terrain;
  roads_cached_ = scene.roads;
  ground_valid_ = true;
  CheckGl("ground upload");
}

void GlRenderer::DrawOne(const DrawItem& item, const Program& program, const Eigen::Matrix4d& PV) {
  const GpuModel& gpu = ModelOnGpu(item.model);
  const assets::Model& model = *item.model;
  gl_.Uniform1ui(program.entity, item.entity_id);
  for (size_t n = 0; n < model.nodes.size(); ++n) {
    if (model.nodes[n].meshes.empty()) continue;
    if (!item.node_visible.empty() && !item.node_visible[n]) continue;
    const Eigen::Matrix4d& X = item.X_WN[n];
    const Eigen::Matrix3d A = X.block<3, 3>(0, 0);
    const double det = A.determinant();
    if (!(std::fabs(det) > 1e-15)) continue;  // collapsed node: nothing to see
    gl_.UniformMatrix4fv(program.mvp, 1, GL_FALSE, ToGl(PV * X).data());
    if (program.model >= 0) gl_.UniformMatrix4fv(program.model, 1, GL_FALSE, ToGl(X).data());
    if (program.normal >= 0)
      gl_.UniformMatrix3fv(program.normal, 1, GL_FALSE, ToGl3(A.inverse().transpose()).data());
    for (int k : model.nodes[n].meshes) {
      if (program.rgb >= 0) {
        const int mat = model.meshes[k].material_index;
        const Rgb& c = item.material_rgb.empty() ? model.materials[mat].base_rgb : item.material_rgb[mat];
        gl_.Uniform3fv(program.rgb, 1, c.data());
      }
      gl_.BindVertexArray(gpu.meshes[k].vao);
      gl_.DrawElements(GL_TRIANGLES, gpu.meshes[k].index_count, GL_UNSIGNED_INT, nullptr);
    }
  }
}

void GlRenderer::UseProgram(const Program& program, const RenderScene& scene) {
  gl_.UseProgram(program.id);
  if (program.sun_dir >= 0) {
    const Eigen::Vector3f sun = scene.lighting.sun_dir_W.normalized().cast<float>();
    gl_.Uniform3fv(program.sun_dir, 1, sun.data());
    gl_.Uniform1f(program.sun, static_cast<float>(scene.lighting.sun_intensity));
    gl_.Uniform1f(program.ambient, static_cast<float>(scene.lighting.ambient));
  }
}

void GlRenderer::DrawScene(const RenderScene& scene, bool colour, bool ground, uint32_t only_entity) {
  const Eigen::Matrix4d PV =
      scene.camera.ProjectionMatrix(scene.near_m, scene.far_m) * scene.camera.ViewMatrix();
  if (ground) {
    UpdateGround(scene);
    const Program& program = colour ? shaded_[static_cast<int>(scene.terrain.texture)] : ids_only_;
    UseProgram(program, scene);
    const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
    auto ground_uniforms = [&](const Program& p) {
      gl_.UniformMatrix4fv(p.mvp, 1, GL_FALSE, ToGl(PV).data());
      if (p.model >= 0) gl_.UniformMatrix4fv(p.model, 1, GL_FALSE, ToGl(I).data());
      if (p.normal >= 0)
        gl_.UniformMatrix3fv(p.normal, 1, GL_FALSE, ToGl3(Eigen::Matrix3d::Identity()).data());
      gl_.Uniform1ui(p.entity, 0u);
    };
    ground_uniforms(program);
    if (program.rgb >= 0) gl_.Uniform3fv(program.rgb, 1, scene.terrain.colour.data());
    gl_.BindVertexArray(terrain_mesh_.vao);
    gl_.DrawElements(GL_TRIANGLES, terrain_mesh_.index_count, GL_UNSIGNED_INT, nullptr);
    if (roads_mesh_.vao) {
      const Program& road_program =
          colour ? shaded_[static_cast<int>(GroundTexture::kAsphalt)] : ids_only_;
      UseProgram(road_program, scene);
      ground_uniforms(road_program);
      // Pulled toward the camera in depth so they never fight with the terrain.
      gl_.Enable(GL_POLYGON_OFFSET_FILL);
      gl_.PolygonOffset(-1.0f, -4.0f);
      // Each road has its own colour: draw them one index range at a time.
      gl_.BindVertexArray(roads_mesh_.vao);
      size_t first_quad = 0;
      for (size_t r = 0; r < scene.roads.size(); ++r) {
        if (road_program.rgb >= 0) gl_.Uniform3fv(road_program.rgb, 1, scene.roads[r].colour.data());
        gl_.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(road_quads_[r] * 6), GL_UNSIGNED_INT,
                         reinterpret_cast<const void*>(first_quad * 6 * sizeof(uint32_t)));
        first_quad += road_quads_[r];
      }
      gl_.Disable(GL_POLYGON_OFFSET_FILL);
    }
  }
  const Program& program = colour ? shaded_[static_cast<int>(GroundTexture::kNone)] : ids_only_;
  UseProgram(program, scene);
  for (const DrawItem& item : scene.items)
    if (only_entity == 0 || item.entity_id == only_entity) DrawOne(item, program, PV);
  gl_.BindVertexArray(0);
}

void GlRenderer::DoRender(const RenderScene& scene, Passes passes, FrameBuffers* out) {
  context_->Activate();
  const int W = width_px(), H = height_px();
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl_.Viewport(0, 0, W, H);
  gl_.Disable(GL_SCISSOR_TEST);
  const bool colour = passes == Passes::kColourAndIds;
  const GLenum both[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  const GLenum ids_only[] = {GL_NONE, GL_COLOR_ATTACHMENT1};
  gl_.DrawBuffers(2, colour ? both : ids_only);
  // Clear: sky colour (sRGB-encoded like the shaded output), id 0, far depth.
  const Rgb& sky = scene.lighting.sky;
  const float clear_rgb[4] = {SrgbEncode(sky[0]), SrgbEncode(sky[1]), SrgbEncode(sky[2]), 1.0f};
  const GLuint clear_id[4] = {0, 0, 0, 0};
  const float clear_depth = 1.0f;
  if (colour) gl_.ClearBufferfv(GL_COLOR, 0, clear_rgb);
  gl_.ClearBufferuiv(GL_COLOR, 1, clear_id);
  gl_.ClearBufferfv(GL_DEPTH, 0, &clear_depth);

  DrawScene(scene, colour, true, 0);

  // Read back into the caller's buffers, flipping GL's bottom-up rows to top row first.
  out->width_px = W;
  out->height_px = H;
  gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
  const size_t n = static_cast<size_t>(W) * H;
  if (colour) {
    rgba_scratch_.resize(n * 4);
    gl_.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl_.ReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, rgba_scratch_.data());
    out->rgb.resize(n * 3);
    for (int y = 0; y < H; ++y) {
      const uint8_t* src = rgba_scratch_.data() + static_cast<size_t>(H - 1 - y) * W * 4;
      uint8_t* dst = out->rgb.data() + static_cast<size_t>(y) * W * 3;
      for (int x = 0; x < W; ++x) {
        dst[3 * x] = src[4 * x];
        dst[3 * x + 1] = src[4 * x + 1];
        dst[3 * x + 2] = src[4 * x + 2];
      }
    }
  } else {
    out->rgb.clear();
  }
  out->ids.resize(n);
  gl_.ReadBuffer(GL_COLOR_ATTACHMENT1);
  gl_.ReadPixels(0, 0, W, H, GL_RED_INTEGER, GL_UNSIGNED_INT, out->ids.data());
  row_scratch_.resize(W);
  for (int y = 0; y < H / 2; ++y) {
    uint32_t* top = out->ids.data() + static_cast<size_t>(y) * W;
    uint32_t* bottom = out->ids.data() + static_cast<size_t>(H - 1 - y) * W;
    std::copy_n(top, W, row_scratch_.data());
    std::copy_n(bottom, W, top);
    std::copy_n(row_scratch_.data(), W, bottom);
  }
  CheckGl("render");
}

std::vector<EntityPixels> GlRenderer::DoRenderSilhouettes(const RenderScene& scene,
                                                          const std::vector<uint32_t>& ids) {
  context_->Activate();
  const int W = width_px(), H = height_px();
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl_.Viewport(0, 0, W, H);
  const GLenum ids_only[] = {GL_NONE, GL_COLOR_ATTACHMENT1};
  gl_.DrawBuffers(2, ids_only);
  gl_.ReadBuffer(GL_COLOR_ATTACHMENT1);
  gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl_.Enable(GL_SCISSOR_TEST);
  const geometry::PinholeCamera& cam = scene.camera;

  std::vector<EntityPixels> out;
  for (uint32_t id : ids) {
    EntityPixels result;
    result.entity_id = id;
    // Image-space bounds of the entity from its meshes' boxes; the whole image when any corner
    // is too close to (or behind) the camera to project.
    double u0 = std::numeric_limits<double>::max(), v0 = u0, u1 = -u0, v1 = -u0;
    bool any = false, full = false;
    for (const DrawItem& item : scene.items) {
      if (item.entity_id != id || id == 0) continue;
      const assets::Model& model = *item.model;
      for (size_t n = 0; n < model.nodes.size() && !full; ++n) {
        if (!item.node_visible.empty() && !item.node_visible[n]) continue;
        for (int k : model.nodes[n].meshes) {
          const assets::Mesh& mesh = model.meshes[k];
          for (int corner = 0; corner < 8; ++corner) {
            const Eigen::Vector4d p_N((corner & 1) ? mesh.bounds_max_N_m[0] : mesh.bounds_min_N_m[0],
                                      (corner & 2) ? mesh.bounds_max_N_m[1] : mesh.bounds_min_N_m[1],
                                      (corner & 4) ? mesh.bounds_max_N_m[2] : mesh.bounds_min_N_m[2], 1);
            const Eigen::Vector3d p_W = (item.X_WN[n] * p_N).head<3>();
            Eigen::Vector2d uv;
            if (cam.ToCamera(p_W).z() <= scene.near_m || !cam.Project(p_W, &uv)) {
              full = true;
              break;
            }
            any = true;
            u0 = std::min(u0, uv.x());
            u1 = std::max(u1, uv.x());
            v0 = std::min(v0, uv.y());
            v1 = std::max(v1, uv.y());
          }
        }
      }
    }
    if (!any && !full) {
      out.push_back(result);
      continue;
    }
    // Scissor rectangle (top-first pixel rows), one pixel of margin, clipped to the image.
    int x0 = 0, y0 = 0, x1 = W, y1 = H;
    if (!full) {
      x0 = std::max(0, static_cast<int>(std::floor(u0)) - 1);
      y0 = std::max(0, static_cast<int>(std::floor(v0)) - 1);
      x1 = std::min(W, static_cast<int>(std::ceil(u1)) + 1);
      y1 = std::min(H, static_cast<int>(std::ceil(v1)) + 1);
    }
    if (x1 <= x0 || y1 <= y0) {
      out.push_back(result);
      continue;
    }
    const int w = x1 - x0, h = y1 - y0;
    gl_.Scissor(x0, H - y1, w, h);
    const GLuint clear_id[4] = {0, 0, 0, 0};
    const float clear_depth = 1.0f;
    gl_.ClearBufferuiv(GL_COLOR, 1, clear_id);
    gl_.ClearBufferfv(GL_DEPTH, 0, &clear_depth);
    DrawScene(scene, false, false, id);
    id_scratch_.resize(static_cast<size_t>(w) * h);
    gl_.ReadPixels(x0, H - y1, w, h, GL_RED_INTEGER, GL_UNSIGNED_INT, id_scratch_.data());
    int bx0 = W, by0 = H, bx1 = -1, by1 = -1;
    for (int r = 0; r < h; ++r) {
      const int y = y1 - 1 - r;  // GL row r of the rectangle is image row y
      const uint32_t* row = id_scratch_.data() + static_cast<size_t>(r) * w;
      for (int c = 0; c < w; ++c) {
        if (row[c] != id) continue;
        ++result.pixel_count;
        bx0 = std::min(bx0, x0 + c);
        bx1 = std::max(bx1, x0 + c);
        by0 = std::min(by0, y);
        by1 = std::max(by1, y);
      }
    }
    if (result.pixel_count > 0) result.box = BoundingBox{double(bx0), double(by0), double(bx1 - bx0 + 1), double(by1 - by0 + 1)};
    out.push_back(result);
  }
  gl_.Disable(GL_SCISSOR_TEST);
  CheckGl("silhouettes");
  return out;
}

}  // namespace skytrack::sim::render::internal
