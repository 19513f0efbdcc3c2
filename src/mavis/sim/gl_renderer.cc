#include "mavis/sim/gl_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>
#include <utility>

#include <fmt/format.h>
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <opencv2/core.hpp>

#include "mavis/base/errors.h"
#include "mavis/sim/internal/egl_context.h"
#include "mavis/sim/internal/gl_shaders.h"
#include "mavis/sim/scene_builder.h"

namespace mavis::sim {
namespace internal {

namespace {

constexpr GLenum kTextureMaxAnisotropy = 0x84FE;  // GL 4.6 / EXT_texture_filter_anisotropic

GLuint CompileShader(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {};
    glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
    MAVIS_CHECK(false, "shader does not compile: {}", log);
  }
  return shader;
}

GLuint LinkProgram(const char* vertex, const char* fragment) {
  const GLuint vs = CompileShader(GL_VERTEX_SHADER, vertex);
  const GLuint fs = CompileShader(GL_FRAGMENT_SHADER, fragment);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {};
    glGetProgramInfoLog(program, sizeof(log), nullptr, log);
    MAVIS_CHECK(false, "shader program does not link: {}", log);
  }
  glDeleteShader(vs);
  glDeleteShader(fs);
  return program;
}

void CheckGl(const char* where) {
  const GLenum e = glGetError();
  MAVIS_CHECK(e == GL_NO_ERROR, "OpenGL error 0x{:x} in {}", e, where);
}

bool HasExtension(const char* name) {
  GLint n = 0;
  glGetIntegerv(GL_NUM_EXTENSIONS, &n);
  for (GLint i = 0; i < n; ++i) {
    const GLubyte* e = glGetStringi(GL_EXTENSIONS, static_cast<GLuint>(i));
    if (e != nullptr && std::string(reinterpret_cast<const char*>(e)) == name) return true;
  }
  return false;
}

Eigen::Matrix4f ToGl(const Eigen::Matrix4d& m) { return m.cast<float>(); }

// Interleaved vertex: position (3), normal (3), uv (2).
struct Vertex {
  float p[3];
  float n[3];
  float uv[2];
};

// Vertices of a mesh, in frame M or (with T) in the world. Meshes without normals are
// flat-shaded: their vertices are split per triangle.
void AppendVertices(const Mesh& mesh, const SE3d* T_world_mesh, std::vector<Vertex>* vertices,
                    std::vector<GLuint>* indices) {
  const Eigen::Matrix3f R = T_world_mesh
                                ? Eigen::Matrix3f(T_world_mesh->rotation().matrix().cast<float>())
                                : Eigen::Matrix3f::Identity();
  const auto position = [&](int i) -> Eigen::Vector3f {
    const Eigen::Vector3f& v = mesh.vertices[i];
    return T_world_mesh ? (*T_world_mesh * v.cast<double>()).cast<float>() : v;
  };
  const auto push = [&](const Eigen::Vector3f& p, const Eigen::Vector3f& n, int i) {
    Vertex out{};
    for (int k = 0; k < 3; ++k) {
      out.p[k] = p[k];
      out.n[k] = n[k];
    }
    if (!mesh.uvs.empty()) {
      out.uv[0] = mesh.uvs[i].x();
      out.uv[1] = mesh.uvs[i].y();
    }
    vertices->push_back(out);
  };
  const GLuint base = static_cast<GLuint>(vertices->size());
  if (!mesh.normals.empty()) {
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
      push(position(static_cast<int>(i)), R * mesh.normals[i], static_cast<int>(i));
    }
    for (const Eigen::Vector3i& t : mesh.triangles) {
      for (int k = 0; k < 3; ++k) indices->push_back(base + static_cast<GLuint>(t[k]));
    }
    return;
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3f a = position(t[0]);
    const Eigen::Vector3f b = position(t[1]);
    const Eigen::Vector3f c = position(t[2]);
    Eigen::Vector3f n = (b - a).cross(c - a);
    n = n.norm() > 0 ? n.normalized() : Eigen::Vector3f::UnitZ();
    const GLuint first = static_cast<GLuint>(vertices->size());
    push(a, n, t[0]);
    push(b, n, t[1]);
    push(c, n, t[2]);
    for (GLuint k = 0; k < 3; ++k) indices->push_back(first + k);
  }
}

}  // namespace

struct DrawBatch {
  GLuint vao = 0;
  GLuint vbo = 0;
  GLuint ibo = 0;
  GLsizei num_indices = 0;
  int material = 0;
  int mesh_index = -1;  // moving meshes: index into the scene; static batches: -1
  SE3d T_world_model;   // identity for static batches (baked into the world)
};

struct RenderTarget {
  GLuint fbo = 0;
  GLuint colour = 0;
  GLuint inverse_depth = 0;
  GLuint depth = 0;
};

struct GlScene {
  GLuint program = 0;
  GLuint shadow_program = 0;
  std::vector<GLuint> textures;
  std::vector<Material> materials;
  std::vector<DrawBatch> batches;
  Lighting lighting;
  Eigen::AlignedBox3d bounds;
  bool clip_control = false;  // reversed-z depth with glClipControl
  float anisotropy = 1.0f;
  // Shadow map of the sun.
  GLuint shadow_fbo = 0;
  GLuint shadow_texture = 0;
  Eigen::Matrix4d light_clip_from_world = Eigen::Matrix4d::Identity();
  bool shadow_dirty = true;
  std::map<std::tuple<int, int, bool>, RenderTarget> targets;  // (width, height, rgb)
  // Uniform locations of `program`.
  GLint u_clip_from_model = -1, u_cam_from_model = -1, u_cam_normal = -1, u_light_from_model = -1,
        u_texture = -1, u_shadow_map = -1, u_has_texture = -1, u_shadows = -1, u_grey = -1,
        u_albedo = -1, u_sun_cam = -1, u_sun = -1, u_ambient = -1, u_gain = -1;
  GLint u_shadow_light_from_model = -1;

  RenderTarget& Target(int width, int height, bool rgb) {
    auto it = targets.find({width, height, rgb});
    if (it != targets.end()) return it->second;
    RenderTarget t;
    glGenFramebuffers(1, &t.fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
    const auto renderbuffer = [&](GLenum format, GLenum attachment) {
      GLuint rb = 0;
      glGenRenderbuffers(1, &rb);
      glBindRenderbuffer(GL_RENDERBUFFER, rb);
      glRenderbufferStorage(GL_RENDERBUFFER, format, width, height);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, rb);
      return rb;
    };
    t.colour = renderbuffer(rgb ? GL_RGBA8 : GL_R8, GL_COLOR_ATTACHMENT0);
    t.inverse_depth = renderbuffer(GL_R32F, GL_COLOR_ATTACHMENT1);
    t.depth = renderbuffer(GL_DEPTH_COMPONENT32F, GL_DEPTH_ATTACHMENT);
    MAVIS_CHECK(glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE,
                "framebuffer {}x{} incomplete", width, height);
    CheckGl("render target");
    return targets.emplace(std::tuple{width, height, rgb}, t).first->second;
  }
};

}  // namespace internal

using internal::CheckGl;
using internal::ToGl;

void GlRendererOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(max_anisotropy, 1);
  MAVIS_CHECK_OPTION_GE(shadow_map_px, 64);
  MAVIS_CHECK_OPTION_LE(shadow_map_px, 16384);
  MAVIS_CHECK_OPTION_GT(near_m, 0.0);
  MAVIS_CHECK_OPTION_GT(far_m, near_m);
}

std::unique_ptr<GlRenderer> GlRenderer::Create(const Scene& scene, const GlRendererOptions& options,
                                               std::string* error) {
  options.Check();
  CheckScene(scene);
  std::unique_ptr<internal::EglContext> context = internal::EglContext::Create(error);
  if (!context) return nullptr;
  std::unique_ptr<GlRenderer> renderer(new GlRenderer(options, std::move(context)));
  renderer->Upload(scene);
  return renderer;
}

GlRenderer::GlRenderer(const GlRendererOptions& options,
                       std::unique_ptr<internal::EglContext> context)
    : options_(options), context_(std::move(context)), gl_(new internal::GlScene) {}

GlRenderer::~GlRenderer() {
  context_->MakeCurrent();
  for (const internal::DrawBatch& b : gl_->batches) {
    glDeleteVertexArrays(1, &b.vao);
    glDeleteBuffers(1, &b.vbo);
    glDeleteBuffers(1, &b.ibo);
  }
  glDeleteTextures(static_cast<GLsizei>(gl_->textures.size()), gl_->textures.data());
  for (auto& [key, t] : gl_->targets) {
    glDeleteFramebuffers(1, &t.fbo);
    const GLuint rbs[] = {t.colour, t.inverse_depth, t.depth};
    glDeleteRenderbuffers(3, rbs);
  }
  if (gl_->shadow_fbo != 0) glDeleteFramebuffers(1, &gl_->shadow_fbo);
  if (gl_->shadow_texture != 0) glDeleteTextures(1, &gl_->shadow_texture);
  glDeleteProgram(gl_->program);
  glDeleteProgram(gl_->shadow_program);
}

std::string GlRenderer::description() const {
  return fmt::format("{}, OpenGL {}", context_->renderer(), context_->version());
}

void GlRenderer::Upload(const Scene& scene) {
  context_->MakeCurrent();
  internal::GlScene& g = *gl_;
  num_meshes_ = static_cast<int>(scene.meshes.size());
  g.materials = scene.materials;
  g.lighting = scene.lighting;
  g.bounds = scene.Bounds();
  g.clip_control = (context_->major_version() > 4 ||
                    (context_->major_version() == 4 && context_->minor_version() >= 5)) ||
                   internal::HasExtension("GL_ARB_clip_control");
  if (internal::HasExtension("GL_EXT_texture_filter_anisotropic") ||
      internal::HasExtension("GL_ARB_texture_filter_anisotropic")) {
    float max_anisotropy = 1.0f;
    glGetFloatv(0x84FF, &max_anisotropy);  // GL_MAX_TEXTURE_MAX_ANISOTROPY
    g.anisotropy = std::min(static_cast<float>(options_.max_anisotropy), max_anisotropy);
  }

  g.program = internal::LinkProgram(internal::kSceneVertexShader, internal::kSceneFragmentShader);
  g.shadow_program =
      internal::LinkProgram(internal::kShadowVertexShader, internal::kShadowFragmentShader);
  const auto loc = [&](const char* name) { return glGetUniformLocation(g.program, name); };
  g.u_clip_from_model = loc("u_clip_from_model");
  g.u_cam_from_model = loc("u_cam_from_model");
  g.u_cam_normal = loc("u_cam_normal");
  g.u_light_from_model = loc("u_light_from_model");
  g.u_texture = loc("u_texture");
  g.u_shadow_map = loc("u_shadow_map");
  g.u_has_texture = loc("u_has_texture");
  g.u_shadows = loc("u_shadows");
  g.u_grey = loc("u_grey");
  g.u_albedo = loc("u_albedo");
  g.u_sun_cam = loc("u_sun_cam");
  g.u_sun = loc("u_sun");
  g.u_ambient = loc("u_ambient");
  g.u_gain = loc("u_gain");
  g.u_shadow_light_from_model = glGetUniformLocation(g.shadow_program, "u_light_from_model");

  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  for (const Texture& texture : scene.textures) {
    cv::Mat image = texture.image.isContinuous() ? texture.image : texture.image.clone();
    GLuint id = 0;
    glGenTextures(1, &id);
    glBindTexture(GL_TEXTURE_2D, id);
    if (image.channels() == 1) {
      glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, image.cols, image.rows, 0, GL_RED, GL_UNSIGNED_BYTE,
                   image.data);
      const GLint swizzle[] = {GL_RED, GL_RED, GL_RED, GL_ONE};
      glTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_SWIZZLE_RGBA, swizzle);
    } else {
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, image.cols, image.rows, 0, GL_BGR, GL_UNSIGNED_BYTE,
                   image.data);
    }
    if (options_.mipmaps) glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER,
                    options_.mipmaps ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    if (g.anisotropy > 1.0f && options_.mipmaps) {
      glTexParameterf(GL_TEXTURE_2D, internal::kTextureMaxAnisotropy, g.anisotropy);
    }
    g.textures.push_back(id);
  }
  CheckGl("texture upload");

  // Static meshes are baked into world coordinates, one batch per material; moving meshes
  // keep their frame and get one batch each.
  std::map<int, std::pair<std::vector<internal::Vertex>, std::vector<GLuint>>> static_geometry;
  const auto make_batch = [&](const std::vector<internal::Vertex>& vertices,
                              const std::vector<GLuint>& indices, int material, int mesh_index,
                              const SE3d& T_world_model) {
    internal::DrawBatch b;
    b.material = material;
    b.mesh_index = mesh_index;
    b.T_world_model = T_world_model;
    b.num_indices = static_cast<GLsizei>(indices.size());
    glGenVertexArrays(1, &b.vao);
    glBindVertexArray(b.vao);
    glGenBuffers(1, &b.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, b.vbo);
    glBufferData(GL_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(vertices.size() * sizeof(internal::Vertex)),
                 vertices.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &b.ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(GLuint)),
                 indices.data(), GL_STATIC_DRAW);
    const GLsizei stride = sizeof(internal::Vertex);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(internal::Vertex, p)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(internal::Vertex, n)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(internal::Vertex, uv)));
    glBindVertexArray(0);
    g.batches.push_back(b);
  };
  for (int i = 0; i < num_meshes_; ++i) {
    const Mesh& mesh = scene.meshes[i];
    if (mesh.triangles.empty()) continue;
    if (mesh.moving) {
      std::vector<internal::Vertex> vertices;
      std::vector<GLuint> indices;
      internal::AppendVertices(mesh, nullptr, &vertices, &indices);
      make_batch(vertices, indices, mesh.material, i, mesh.T_world_mesh);
    } else {
      auto& [vertices, indices] = static_geometry[mesh.material];
      internal::AppendVertices(mesh, &mesh.T_world_mesh, &vertices, &indices);
    }
  }
  for (const auto& [material, geometry] : static_geometry) {
    make_batch(geometry.first, geometry.second, material, -1, SE3d());
  }
  CheckGl("geometry upload");

  if (g.lighting.shadows && !g.bounds.isEmpty()) {
    glGenTextures(1, &g.shadow_texture);
    glBindTexture(GL_TEXTURE_2D, g.shadow_texture);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, options_.shadow_map_px,
                 options_.shadow_map_px, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
    const float border[] = {1.0f, 1.0f, 1.0f, 1.0f};  // outside the map: lit
    glTexParameterfv(GL_TEXTURE_2D, GL_TEXTURE_BORDER_COLOR, border);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    glGenFramebuffers(1, &g.shadow_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, g.shadow_fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, g.shadow_texture, 0);
    glDrawBuffer(GL_NONE);
    glReadBuffer(GL_NONE);
    MAVIS_CHECK(glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE);
    // An orthographic view along the sun's rays that holds the whole scene (plus a margin for
    // moving meshes).
    const Eigen::Vector3d to_sun = g.lighting.sun_direction_world.normalized();
    const Eigen::Vector3d z = -to_sun;
    const Eigen::Vector3d x =
        (std::abs(z.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX())
            .cross(z)
            .normalized();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Matrix3d R_light_world;
    R_light_world << x.transpose(), y.transpose(), z.transpose();
    Eigen::AlignedBox3d light_box;
    const Eigen::Vector3d margin = Eigen::Vector3d::Constant(0.5);
    const Eigen::AlignedBox3d world(g.bounds.min() - margin, g.bounds.max() + margin);
    for (int c = 0; c < 8; ++c) {
      light_box.extend(R_light_world *
                       world.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
    }
    const Eigen::Vector3d lo = light_box.min();
    const Eigen::Vector3d hi = light_box.max();
    Eigen::Matrix4d ortho = Eigen::Matrix4d::Identity();
    for (int k = 0; k < 3; ++k) {
      ortho(k, k) = 2.0 / (hi[k] - lo[k]);
      ortho(k, 3) = -(hi[k] + lo[k]) / (hi[k] - lo[k]);
    }
    Eigen::Matrix4d light_from_world = Eigen::Matrix4d::Identity();
    light_from_world.topLeftCorner<3, 3>() = R_light_world;
    g.light_clip_from_world = ortho * light_from_world;
    g.shadow_dirty = true;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  CheckGl("upload");
}

void GlRenderer::SetMeshPose(int mesh_index, const SE3d& T_world_mesh) {
  for (internal::DrawBatch& b : gl_->batches) {
    if (b.mesh_index == mesh_index) {
      b.T_world_model = T_world_mesh;
      gl_->shadow_dirty = true;
      return;
    }
  }
  MAVIS_CHECK(false, "mesh {} was not marked moving when the scene was uploaded", mesh_index);
}

void GlRenderer::UpdateMovingMeshes(const Scene& scene) {
  MAVIS_CHECK(static_cast<int>(scene.meshes.size()) == num_meshes_,
              "scene has {} meshes, the renderer {}", scene.meshes.size(), num_meshes_);
  for (internal::DrawBatch& b : gl_->batches) {
    if (b.mesh_index < 0) continue;
    const SE3d& T = scene.meshes[b.mesh_index].T_world_mesh;
    if (T.matrix() != b.T_world_model.matrix()) {
      b.T_world_model = T;
      gl_->shadow_dirty = true;
    }
  }
}

void GlRenderer::RenderShadowMap() {
  internal::GlScene& g = *gl_;
  glBindFramebuffer(GL_FRAMEBUFFER, g.shadow_fbo);
  glViewport(0, 0, options_.shadow_map_px, options_.shadow_map_px);
  glDisable(GL_SCISSOR_TEST);
  if (g.clip_control) glClipControl(GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(2.0f, 4.0f);
  glUseProgram(g.shadow_program);
  for (const internal::DrawBatch& b : g.batches) {
    const Eigen::Matrix4f m = ToGl(g.light_clip_from_world * b.T_world_model.matrix());
    glUniformMatrix4fv(g.u_shadow_light_from_model, 1, GL_FALSE, m.data());
    glBindVertexArray(b.vao);
    glDrawElements(GL_TRIANGLES, b.num_indices, GL_UNSIGNED_INT, nullptr);
  }
  glDisable(GL_POLYGON_OFFSET_FILL);
  g.shadow_dirty = false;
  CheckGl("shadow map");
}

void GlRenderer::Rasterise(const RasterRequest& request, RasterImages* images) {
  const PinholeView& view = request.view;
  MAVIS_CHECK(view.width > 0 && view.height > 0 && view.fu > 0 && view.fv > 0,
              "bad pinhole view {}x{} f {} {}", view.width, view.height, view.fu, view.fv);
  const int row_begin = std::clamp(request.row_begin, 0, view.height);
  const int row_end =
      request.row_end < 0 ? view.height : std::clamp(request.row_end, 0, view.height);
  MAVIS_CHECK(row_begin <= row_end);
  const bool want_colour = request.colour != RasterColour::kNone;
  const bool rgb = request.colour == RasterColour::kRgb;
  if (want_colour) {
    cv::Mat& colour = rgb ? images->rgb : images->grey;
    colour.create(view.height, view.width, rgb ? CV_8UC3 : CV_8UC1);
  }
  if (request.inverse_depth) images->inverse_depth.create(view.height, view.width, CV_32FC1);
  if (row_begin == row_end || (!want_colour && !request.inverse_depth)) return;

  context_->MakeCurrent();
  internal::GlScene& g = *gl_;
  const bool shadows = g.shadow_fbo != 0;
  if (shadows && g.shadow_dirty) RenderShadowMap();

  internal::RenderTarget& target = g.Target(view.width, view.height, rgb);
  glBindFramebuffer(GL_FRAMEBUFFER, target.fbo);
  glViewport(0, 0, view.width, view.height);
  glEnable(GL_SCISSOR_TEST);
  glScissor(0, row_begin, view.width, row_end - row_begin);
  const GLenum draw_buffers[] = {
      static_cast<GLenum>(want_colour ? GL_COLOR_ATTACHMENT0 : GL_NONE),
      static_cast<GLenum>(request.inverse_depth ? GL_COLOR_ATTACHMENT1 : GL_NONE)};
  glDrawBuffers(2, draw_buffers);

  // Projection with w_clip = z_cam. With clip control the depth is reversed (z_ndc = near / z
  // in [0, 1], far at infinity), which keeps float depth precise at every range.
  const double w = view.width;
  const double h = view.height;
  const double n = options_.near_m;
  const double f = options_.far_m;
  Eigen::Matrix4d clip_from_cam = Eigen::Matrix4d::Zero();
  clip_from_cam(0, 0) = 2.0 * view.fu / w;
  clip_from_cam(0, 2) = 2.0 * (view.cu + 0.5) / w - 1.0;
  clip_from_cam(1, 1) = 2.0 * view.fv / h;
  clip_from_cam(1, 2) = 2.0 * (view.cv + 0.5) / h - 1.0;
  clip_from_cam(3, 2) = 1.0;
  if (g.clip_control) {
    glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    clip_from_cam(2, 3) = n;
    glDepthFunc(GL_GREATER);
    glClearDepth(0.0);
  } else {
    clip_from_cam(2, 2) = (f + n) / (f - n);
    clip_from_cam(2, 3) = -2.0 * f * n / (f - n);
    glDepthFunc(GL_LESS);
    glClearDepth(1.0);
  }
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);
  float background[4] = {0, 0, 0, 1};
  const Eigen::Vector3f bg = options_.background * static_cast<float>(request.gain);
  if (rgb) {
    for (int k = 0; k < 3; ++k) background[k] = bg[k];
  } else {
    background[0] = 0.299f * bg[0] + 0.587f * bg[1] + 0.114f * bg[2];
  }
  const float zero[4] = {0, 0, 0, 0};
  if (want_colour) glClearBufferfv(GL_COLOR, 0, background);
  if (request.inverse_depth) glClearBufferfv(GL_COLOR, 1, zero);
  glClear(GL_DEPTH_BUFFER_BIT);

  glUseProgram(g.program);
  const SE3d T_cam_world = request.T_world_cam.inverse();
  const Eigen::Vector3f sun_cam =
      (T_cam_world.rotation() * g.lighting.sun_direction_world.normalized()).cast<float>();
  glUniform3fv(g.u_sun_cam, 1, sun_cam.data());
  glUniform1f(g.u_sun, static_cast<float>(g.lighting.sun_intensity));
  glUniform1f(g.u_ambient, static_cast<float>(g.lighting.ambient_intensity));
  glUniform1f(g.u_gain, static_cast<float>(request.gain));
  glUniform1i(g.u_grey, rgb ? 0 : 1);
  glUniform1i(g.u_shadows, shadows ? 1 : 0);
  glUniform1i(g.u_texture, 0);
  glUniform1i(g.u_shadow_map, 1);
  if (shadows) {
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, g.shadow_texture);
  }
  glActiveTexture(GL_TEXTURE0);
  for (const internal::DrawBatch& b : g.batches) {
    const SE3d T_cam_model = T_cam_world * b.T_world_model;
    const Eigen::Matrix4d cam_from_model = T_cam_model.matrix();
    const Eigen::Matrix4f clip = ToGl(clip_from_cam * cam_from_model);
    const Eigen::Matrix4f cam = ToGl(cam_from_model);
    const Eigen::Matrix3f normal = T_cam_model.rotation().matrix().cast<float>();
    glUniformMatrix4fv(g.u_clip_from_model, 1, GL_FALSE, clip.data());
    glUniformMatrix4fv(g.u_cam_from_model, 1, GL_FALSE, cam.data());
    glUniformMatrix3fv(g.u_cam_normal, 1, GL_FALSE, normal.data());
    if (shadows) {
      const Eigen::Matrix4f light = ToGl(g.light_clip_from_world * b.T_world_model.matrix());
      glUniformMatrix4fv(g.u_light_from_model, 1, GL_FALSE, light.data());
    }
    const Material& material = g.materials[b.material];
    glUniform3fv(g.u_albedo, 1, material.albedo.data());
    glUniform1i(g.u_has_texture, material.texture >= 0 ? 1 : 0);
    if (material.texture >= 0) glBindTexture(GL_TEXTURE_2D, g.textures[material.texture]);
    glBindVertexArray(b.vao);
    glDrawElements(GL_TRIANGLES, b.num_indices, GL_UNSIGNED_INT, nullptr);
  }
  glBindVertexArray(0);

  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  const int rows = row_end - row_begin;
  if (want_colour) {
    cv::Mat& colour = rgb ? images->rgb : images->grey;
    glPixelStorei(GL_PACK_ROW_LENGTH, static_cast<GLint>(colour.step1() / colour.channels()));
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, row_begin, view.width, rows, rgb ? GL_RGB : GL_RED, GL_UNSIGNED_BYTE,
                 colour.ptr(row_begin));
  }
  if (request.inverse_depth) {
    glPixelStorei(GL_PACK_ROW_LENGTH, static_cast<GLint>(images->inverse_depth.step1()));
    glReadBuffer(GL_COLOR_ATTACHMENT1);
    glReadPixels(0, row_begin, view.width, rows, GL_RED, GL_FLOAT,
                 images->inverse_depth.ptr(row_begin));
  }
  glPixelStorei(GL_PACK_ROW_LENGTH, 0);
  glDisable(GL_SCISSOR_TEST);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  CheckGl("Rasterise");
}

}  // namespace mavis::sim
