#include "client/render/scene_renderer.h"

#include <GLES3/gl31.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <utility>

#include "absl/strings/str_cat.h"
#include "client/render/gl_object.h"
#include "client/render/render_program.h"
#include "client/render/view_transform.h"
#include "gl/egl_context.h"
#include "gl/gl_status.h"
#include "image/png_encoder.h"
#include "shaders/render/render_bindings.h"

namespace smoke::render {
namespace {

using bindings::SceneUniforms;
static_assert(sizeof(SceneUniforms) == 2 * 64 + 10 * 16, "std140 layout of SceneUniforms");
static_assert(sizeof(bindings::vec4) == 16 && sizeof(bindings::mat4) == 64);

constexpr float kBackground[4] = {0.10f, 0.11f, 0.13f, 1.0f};
constexpr int kMaxRoomSizeM = 100000;

bindings::vec4 V4(const Vec3& v, float w) { return {v[0], v[1], v[2], w}; }
bindings::mat4 M4(const Mat4& m) {
  bindings::mat4 out{};
  std::copy(m.begin(), m.end(), out.m);
  return out;
}

bool FinitePositive(float v) { return std::isfinite(v) && v > 0.0f; }

absl::Status CheckSettings(const RenderSettings& s) {
  if (s.width < 1 || s.width > kMaxImageSize || s.height < 1 || s.height > kMaxImageSize) {
    return absl::InvalidArgumentError(absl::StrCat("render settings: image size ", s.width, "x",
                                                   s.height, ": each side must be in [1, ",
                                                   kMaxImageSize, "]"));
  }
  if (!FinitePositive(s.full_density)) {
    return absl::InvalidArgumentError(
        absl::StrCat("render settings: full_density ", s.full_density, " must be positive"));
  }
  if (!FinitePositive(s.extinction_per_m)) {
    return absl::InvalidArgumentError(absl::StrCat("render settings: extinction_per_m ",
                                                   s.extinction_per_m, " must be positive"));
  }
  if (!FinitePositive(s.particle_radius_m)) {
    return absl::InvalidArgumentError(absl::StrCat("render settings: particle_radius_m ",
                                                   s.particle_radius_m, " must be positive"));
  }
  if (!(s.particle_opacity > 0.0f && s.particle_opacity <= 1.0f)) {
    return absl::InvalidArgumentError(absl::StrCat("render settings: particle_opacity ",
                                                   s.particle_opacity, " must be in (0, 1]"));
  }
  return absl::OkStatus();
}

// Checks that the grid's values match its geometry (codec/grid_codec.h).
absl::Status CheckGrid(const codec::DecodedGrid& grid) {
  const codec::GridGeometry& g = grid.geometry;
  if (g.nx < 1 || g.ny < 1 || g.nz < 1 || g.nx > codec::kMaxGridDim ||
      g.ny > codec::kMaxGridDim || g.nz > codec::kMaxGridDim) {
    return absl::InvalidArgumentError(absl::StrCat("grid.geometry: dimensions ", g.nx, "x", g.ny,
                                                   "x", g.nz, " outside [1, ", codec::kMaxGridDim,
                                                   "]"));
  }
  if (!std::isfinite(g.cell_size_m) || !(g.cell_size_m > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid.geometry.cell_size_m: ", g.cell_size_m, " must be positive"));
  }
  if (g.lod < 0 || g.lod > codec::kMaxLod) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid.geometry.lod: ", g.lod, " outside [0, ", codec::kMaxLod, "]"));
  }
  const int f = g.factor();
  const int dims[3] = {g.nx, g.ny, g.nz};
  for (int a = 0; a < 3; ++a) {
    const int coded = (dims[a] + f - 1) / f;
    if (g.size[a] < 1 || g.origin[a] < 0 || g.origin[a] > coded - g.size[a]) {
      return absl::InvalidArgumentError(absl::StrCat(
          "grid.geometry: region of interest on axis ", a, " (origin ", g.origin[a], ", size ",
          g.size[a], ") outside the ", coded, " coded cells at lod ", g.lod));
    }
  }
  if (grid.values.size() != static_cast<size_t>(g.coded_cells())) {
    return absl::InvalidArgumentError(absl::StrCat("grid.values: ", grid.values.size(),
                                                   " values for a region of ", g.size[0], "x",
                                                   g.size[1], "x", g.size[2], " coded cells"));
  }
  for (size_t i = 0; i < grid.values.size(); ++i) {
    if (!std::isfinite(grid.values[i]) || grid.values[i] < 0.0f) {
      return absl::InvalidArgumentError(
          absl::StrCat("grid.values[", i, "]: ", grid.values[i], " is not a finite count >= 0"));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckParticles(const codec::DecodedParticles& p) {
  const size_t n = p.x.size();
  if (p.y.size() != n || p.z.size() != n || p.heat.size() != n) {
    return absl::InvalidArgumentError(absl::StrCat("particles: x, y, z, heat have ", n, ", ",
                                                   p.y.size(), ", ", p.z.size(), ", ",
                                                   p.heat.size(), " values"));
  }
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]) || !std::isfinite(p.z[i])) {
      return absl::InvalidArgumentError(absl::StrCat("particles: position ", i, " is not finite"));
    }
  }
  return absl::OkStatus();
}

// A 2D texture of `internal_format` sized for the frame, nearest filtering (read by texelFetch).
GlObject Texture2D(GLenum internal_format, int width, int height) {
  GlObject texture = GlObject::Create(GlKind::kTexture);
  glBindTexture(GL_TEXTURE_2D, texture.id());
  glTexStorage2D(GL_TEXTURE_2D, 1, internal_format, width, height);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return texture;
}

// A framebuffer over `color` (a texture or, with `color_is_renderbuffer`, a renderbuffer; 0:
// none) and the depth texture `depth` (0: none).
absl::StatusOr<GlObject> Framebuffer(GLuint color, bool color_is_renderbuffer, GLuint depth,
                                     const char* name) {
  GlObject fbo = GlObject::Create(GlKind::kFramebuffer);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo.id());
  GLenum draw = GL_NONE;
  if (color != 0) {
    if (color_is_renderbuffer) {
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
    } else {
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color, 0);
    }
    draw = GL_COLOR_ATTACHMENT0;
  }
  if (depth != 0) {
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth, 0);
  }
  glDrawBuffers(1, &draw);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl(absl::StrCat("creating the ", name, " framebuffer")));
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    return absl::UnavailableError(absl::StrCat(
        "the ", name, " framebuffer is incomplete (status 0x", absl::Hex(status), ")"));
  }
  return fbo;
}

// Where a decoded grid lies in the room: the texture box (texture coordinates 0..1 over whole
// coded cells) and the clip box (the cells that exist: the far coded cells of an axis that is
// not a multiple of 2^lod cover fewer grid cells).
struct VolumeBoxes {
  Vec3 texture_min_m;
  Vec3 texture_size_m;
  Vec3 clip_min_m;
  Vec3 clip_max_m;
  float step_m;
};

VolumeBoxes BoxesOf(const codec::GridGeometry& g, const Vec3& room_size_m) {
  VolumeBoxes b{};
  const double h = g.cell_size_m;
  const int f = g.factor();
  const int dims[3] = {g.nx, g.ny, g.nz};
  for (size_t a = 0; a < 3; ++a) {
    const double lo = static_cast<double>(g.origin[a]) * f * h;
    const double size = static_cast<double>(g.size[a]) * f * h;
    const double hi = std::min(lo + size, dims[a] * h);
    b.texture_min_m[a] = static_cast<float>(lo);
    b.texture_size_m[a] = static_cast<float>(size);
    b.clip_min_m[a] = static_cast<float>(lo);
    b.clip_max_m[a] = std::min(static_cast<float>(hi), room_size_m[a]);
  }
  // Half a coded cell per step: every cell is sampled at least once along any ray.
  b.step_m = static_cast<float>(0.5 * f * h);
  return b;
}

}  // namespace

struct SceneRenderer::State {
  RenderSettings settings;
  std::unique_ptr<gl::EglContext> context;
  RenderProgram room_program;
  RenderProgram particle_depth_program;
  RenderProgram particle_color_program;
  RenderProgram composite_program;
  GlObject empty_vao;  // for the draws that generate their vertices from gl_VertexID
  GlObject particle_vao;
  GlObject particle_buffer;
  size_t particle_buffer_bytes = 0;
  GlObject uniforms;
  GlObject room_color;
  GlObject room_depth;
  GlObject particle_color;
  GlObject particle_depth;
  GlObject density;  // 3D, R16F
  std::array<int, 3> density_size = {0, 0, 0};
  GlObject final_color;  // renderbuffer
  GlObject room_fbo;
  GlObject particle_depth_fbo;
  GlObject particle_color_fbo;
  GlObject final_fbo;
  GLint max_3d_texture_size = 0;
  // Scratch, reused from frame to frame.
  std::vector<float> densities;
  std::vector<uint32_t> order;
  std::vector<float> depths;
  std::vector<float> instances;

  ~State() {
    // GL objects are deleted by their members' destructors, which need the context current;
    // members are destroyed in reverse order, so the context (declared first) goes last.
    if (context != nullptr) (void)context->MakeCurrent();
  }
};

SceneRenderer::SceneRenderer(std::unique_ptr<State> state) : state_(std::move(state)) {}
SceneRenderer::~SceneRenderer() = default;

const RenderSettings& SceneRenderer::settings() const { return state_->settings; }

absl::StatusOr<std::unique_ptr<SceneRenderer>> SceneRenderer::Create(
    const RenderSettings& settings) {
  SMOKE_GL_RETURN_IF_ERROR(CheckSettings(settings));
  auto state = std::make_unique<State>();
  state->settings = settings;
  absl::StatusOr<std::unique_ptr<gl::EglContext>> context = gl::EglContext::Create();
  if (!context.ok()) {
    return absl::Status(context.status().code(),
                        absl::StrCat("scene renderer: ", context.status().message()));
  }
  state->context = *std::move(context);
  SMOKE_GL_RETURN_IF_ERROR(state->context->MakeCurrent());
  State& s = *state;

  absl::StatusOr<RenderProgram> program =
      RenderProgram::Load("render/room.vert", "render/room.frag");
  if (!program.ok()) return program.status();
  s.room_program = *std::move(program);
  program = RenderProgram::Load("render/particle.vert", "render/particle.frag",
                                {"SMOKE_PARTICLE_DEPTH_ONLY"});
  if (!program.ok()) return program.status();
  s.particle_depth_program = *std::move(program);
  program = RenderProgram::Load("render/particle.vert", "render/particle.frag");
  if (!program.ok()) return program.status();
  s.particle_color_program = *std::move(program);
  program = RenderProgram::Load("render/composite.vert", "render/composite.frag");
  if (!program.ok()) return program.status();
  s.composite_program = *std::move(program);

  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &s.max_3d_texture_size);
  const int w = settings.width;
  const int h = settings.height;
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  GLint max_texture = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture);
  max_size = std::min(max_size, max_texture);
  if (w > max_size || h > max_size) {
    return absl::InvalidArgumentError(absl::StrCat("render settings: image size ", w, "x", h,
                                                   " exceeds this device's limit of ", max_size));
  }

  s.empty_vao = GlObject::Create(GlKind::kVertexArray);
  s.particle_vao = GlObject::Create(GlKind::kVertexArray);
  s.particle_buffer = GlObject::Create(GlKind::kBuffer);
  glBindVertexArray(s.particle_vao.id());
  glBindBuffer(GL_ARRAY_BUFFER, s.particle_buffer.id());
  glEnableVertexAttribArray(SMOKE_RENDER_ATTR_PARTICLE);
  glVertexAttribPointer(SMOKE_RENDER_ATTR_PARTICLE, 4, GL_FLOAT, GL_FALSE, 4 * sizeof(float),
                        nullptr);
  glVertexAttribDivisor(SMOKE_RENDER_ATTR_PARTICLE, 1);
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);

  s.uniforms = GlObject::Create(GlKind::kBuffer);
  glBindBuffer(GL_UNIFORM_BUFFER, s.uniforms.id());
  glBufferData(GL_UNIFORM_BUFFER, sizeof(SceneUniforms), nullptr, GL_DYNAMIC_DRAW);
  glBindBuffer(GL_UNIFORM_BUFFER, 0);

  s.room_color = Texture2D(GL_RGBA8, w, h);
  s.room_depth = Texture2D(GL_DEPTH_COMPONENT24, w, h);
  s.particle_color = Texture2D(GL_RGBA8, w, h);
  s.particle_depth = Texture2D(GL_DEPTH_COMPONENT24, w, h);
  s.final_color = GlObject::Create(GlKind::kRenderbuffer);
  glBindRenderbuffer(GL_RENDERBUFFER, s.final_color.id());
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
  glBindRenderbuffer(GL_RENDERBUFFER, 0);
  s.density = GlObject::Create(GlKind::kTexture);
  SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl("allocating the render targets"));

  absl::StatusOr<GlObject> fbo = Framebuffer(s.room_color.id(), false, s.room_depth.id(), "room");
  if (!fbo.ok()) return fbo.status();
  s.room_fbo = *std::move(fbo);
  fbo = Framebuffer(0, false, s.particle_depth.id(), "particle depth");
  if (!fbo.ok()) return fbo.status();
  s.particle_depth_fbo = *std::move(fbo);
  fbo = Framebuffer(s.particle_color.id(), false, 0, "particle colour");
  if (!fbo.ok()) return fbo.status();
  s.particle_color_fbo = *std::move(fbo);
  fbo = Framebuffer(s.final_color.id(), true, 0, "final");
  if (!fbo.ok()) return fbo.status();
  s.final_fbo = *std::move(fbo);
  return std::unique_ptr<SceneRenderer>(new SceneRenderer(std::move(state)));
}

absl::StatusOr<Image> SceneRenderer::Render(const SceneInput& scene, const Camera& camera) {
  State& s = *state_;
  const RenderSettings& settings = s.settings;
  const Vec3& room = scene.room_size_m;
  absl::StatusOr<ViewTransform> view =
      ViewTransform::Create(camera, settings.width, settings.height, room);
  if (!view.ok()) return view.status();
  if (room[0] > kMaxRoomSizeM || room[1] > kMaxRoomSizeM || room[2] > kMaxRoomSizeM) {
    return absl::InvalidArgumentError(
        absl::StrCat("room_size_m: larger than ", kMaxRoomSizeM, " m"));
  }
  const bool draw_volume = settings.volume && scene.grid != nullptr;
  if (scene.grid != nullptr) SMOKE_GL_RETURN_IF_ERROR(CheckGrid(*scene.grid));
  if (scene.particles != nullptr) SMOKE_GL_RETURN_IF_ERROR(CheckParticles(*scene.particles));
  const size_t particle_count =
      settings.particles && scene.particles != nullptr ? scene.particles->size() : 0;
  SMOKE_GL_RETURN_IF_ERROR(s.context->MakeCurrent());

  // The density texture: density / full_density per coded cell.
  VolumeBoxes boxes{};
  glActiveTexture(GL_TEXTURE0 + SMOKE_RENDER_TEX_DENSITY);
  glBindTexture(GL_TEXTURE_3D, s.density.id());
  if (draw_volume) {
    const codec::GridGeometry& g = scene.grid->geometry;
    for (int a = 0; a < 3; ++a) {
      if (g.size[static_cast<size_t>(a)] > s.max_3d_texture_size) {
        return absl::ResourceExhaustedError(absl::StrCat(
            "grid: ", g.size[static_cast<size_t>(a)], " coded cells on axis ", a,
            " exceed this device's 3D texture size ", s.max_3d_texture_size,
            " (send a coarser lod or a smaller region)"));
      }
    }
    boxes = BoxesOf(g, room);
    scene.grid->FillDensity(&s.densities);
    const float scale = 1.0f / settings.full_density;
    for (float& d : s.densities) d *= scale;
    const std::array<int, 3> size = {g.size[0], g.size[1], g.size[2]};
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    if (size != s.density_size) {
      // Texture storage is immutable: a new geometry takes a new texture.
      s.density = GlObject::Create(GlKind::kTexture);
      glBindTexture(GL_TEXTURE_3D, s.density.id());
      glTexStorage3D(GL_TEXTURE_3D, 1, GL_R16F, size[0], size[1], size[2]);
      glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
      s.density_size = size;
    }
    glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, size[0], size[1], size[2], GL_RED, GL_FLOAT,
                    s.densities.data());
    SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl("uploading the density grid"));
  } else if (s.density_size[0] == 0) {
    // The sampler must be complete even when the march is off.
    const float zero = 0.0f;
    glTexStorage3D(GL_TEXTURE_3D, 1, GL_R16F, 1, 1, 1);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, 1, 1, 1, GL_RED, GL_FLOAT, &zero);
    s.density_size = {1, 1, 1};
  }

  // Particles, sorted back to front for "over" blending.
  if (particle_count > 0) {
    const codec::DecodedParticles& p = *scene.particles;
    s.depths.resize(particle_count);
    for (size_t i = 0; i < particle_count; ++i) {
      s.depths[i] = view->ViewDepth({p.x[i], p.y[i], p.z[i]});
    }
    s.order.resize(particle_count);
    std::iota(s.order.begin(), s.order.end(), 0u);
    std::sort(s.order.begin(), s.order.end(),
              [&](uint32_t a, uint32_t b) { return s.depths[a] > s.depths[b]; });
    s.instances.resize(particle_count * 4);
    for (size_t i = 0; i < particle_count; ++i) {
      const uint32_t k = s.order[i];
      s.instances[i * 4] = p.x[k];
      s.instances[i * 4 + 1] = p.y[k];
      s.instances[i * 4 + 2] = p.z[k];
      s.instances[i * 4 + 3] = std::clamp(p.heat[k], 0.0f, 1.0f);
    }
    const size_t bytes = s.instances.size() * sizeof(float);
    glBindBuffer(GL_ARRAY_BUFFER, s.particle_buffer.id());
    if (bytes > s.particle_buffer_bytes) {
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), s.instances.data(),
                   GL_STREAM_DRAW);
      s.particle_buffer_bytes = bytes;
    } else {
      glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(bytes), s.instances.data());
    }
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl("uploading the particles"));
  }

  SceneUniforms u{};
  u.view_projection = M4(view->view_projection());
  u.inverse_view_projection = M4(view->inverse_view_projection());
  u.eye_m = V4(view->eye(), 1.0f);
  u.room_size_m = V4(room, 0.0f);
  u.camera_right = V4(view->right(), settings.particle_radius_m);
  u.camera_up = V4(view->up(), settings.particle_opacity);
  u.volume_texture_min_m = V4(boxes.texture_min_m, draw_volume ? 1.0f : 0.0f);
  u.volume_texture_size_m = V4(boxes.texture_size_m, 0.0f);
  u.volume_clip_min_m = V4(boxes.clip_min_m, boxes.step_m);
  u.volume_clip_max_m = V4(boxes.clip_max_m, settings.extinction_per_m);
  const float w = static_cast<float>(settings.width);
  const float h = static_cast<float>(settings.height);
  u.viewport = {w, h, 1.0f / w, 1.0f / h};
  u.particle_flags = {particle_count > 0 ? 1.0f : 0.0f, 0.0f, 0.0f, 0.0f};
  glBindBuffer(GL_UNIFORM_BUFFER, s.uniforms.id());
  glBufferSubData(GL_UNIFORM_BUFFER, 0, sizeof(u), &u);
  glBindBuffer(GL_UNIFORM_BUFFER, 0);
  glBindBufferBase(GL_UNIFORM_BUFFER, SMOKE_RENDER_UBO_SCENE, s.uniforms.id());

  glViewport(0, 0, settings.width, settings.height);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);

  // 1. The room: colour and depth.
  glBindFramebuffer(GL_FRAMEBUFFER, s.room_fbo.id());
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glClearColor(kBackground[0], kBackground[1], kBackground[2], kBackground[3]);
  glClearDepthf(1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(s.room_program.id());
  glBindVertexArray(s.empty_vao.id());
  glDrawArrays(GL_TRIANGLES, 0, SMOKE_RENDER_ROOM_VERTICES);
  SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl("drawing the room"));

  glActiveTexture(GL_TEXTURE0 + SMOKE_RENDER_TEX_ROOM_DEPTH);
  glBindTexture(GL_TEXTURE_2D, s.room_depth.id());

  // 2. The particles' nearest depth, then their premultiplied colour, back to front.
  glBindFramebuffer(GL_FRAMEBUFFER, s.particle_depth_fbo.id());
  glClear(GL_DEPTH_BUFFER_BIT);
  glBindFramebuffer(GL_FRAMEBUFFER, s.particle_color_fbo.id());
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  if (particle_count > 0) {
    const auto instances = static_cast<GLsizei>(particle_count);
    glBindVertexArray(s.particle_vao.id());
    glBindFramebuffer(GL_FRAMEBUFFER, s.particle_depth_fbo.id());
    glUseProgram(s.particle_depth_program.id());
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, instances);
    glBindFramebuffer(GL_FRAMEBUFFER, s.particle_color_fbo.id());
    glDisable(GL_DEPTH_TEST);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glUseProgram(s.particle_color_program.id());
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, instances);
    glDisable(GL_BLEND);
    SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl("drawing the particles"));
  }

  // 3. The volume march and the final composite.
  glDisable(GL_DEPTH_TEST);
  glBindFramebuffer(GL_FRAMEBUFFER, s.final_fbo.id());
  glActiveTexture(GL_TEXTURE0 + SMOKE_RENDER_TEX_ROOM_COLOR);
  glBindTexture(GL_TEXTURE_2D, s.room_color.id());
  glActiveTexture(GL_TEXTURE0 + SMOKE_RENDER_TEX_PARTICLE_COLOR);
  glBindTexture(GL_TEXTURE_2D, s.particle_color.id());
  glActiveTexture(GL_TEXTURE0 + SMOKE_RENDER_TEX_PARTICLE_DEPTH);
  glBindTexture(GL_TEXTURE_2D, s.particle_depth.id());
  glActiveTexture(GL_TEXTURE0 + SMOKE_RENDER_TEX_DENSITY);
  glBindTexture(GL_TEXTURE_3D, s.density.id());
  glUseProgram(s.composite_program.id());
  glBindVertexArray(s.empty_vao.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl("compositing the frame"));

  Image image;
  image.width = settings.width;
  image.height = settings.height;
  const size_t row = static_cast<size_t>(settings.width) * 4;
  image.rgba.resize(row * static_cast<size_t>(settings.height));
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, settings.width, settings.height, GL_RGBA, GL_UNSIGNED_BYTE,
               image.rgba.data());
  glBindVertexArray(0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl("reading the frame back"));
  // GL's rows run bottom to top; Image's top to bottom.
  const auto row_start = [&](int y) {
    return image.rgba.begin() + static_cast<std::ptrdiff_t>(row * static_cast<size_t>(y));
  };
  for (int y = 0; y < settings.height / 2; ++y) {
    std::swap_ranges(row_start(y), row_start(y + 1), row_start(settings.height - 1 - y));
  }
  return image;
}

Camera DefaultCamera(const std::array<float, 3>& room_size_m) {
  // Outside the (x = 0, z = 0) corner at nine tenths of the height, looking at the room's
  // centre a little below half height; the near walls are seen from outside and so not drawn.
  // The eye backs off along that line until every corner of the room is inside the image
  // (16:9 or wider) with a small margin.
  const Vec3 size = {std::max(room_size_m[0], 0.1f), std::max(room_size_m[1], 0.1f),
                     std::max(room_size_m[2], 0.1f)};
  const Vec3 target = {0.5f * size[0], 0.4f * size[1], 0.5f * size[2]};
  const Vec3 toward_eye = {-0.5f * size[0], 0.5f * size[1], -0.5f * size[2]};
  Camera camera{{0.0f, 0.0f, 0.0f}, target, 60.0f};
  const auto fits = [&](float k) {
    camera.eye_m = {target[0] + k * toward_eye[0], target[1] + k * toward_eye[1],
                    target[2] + k * toward_eye[2]};
    absl::StatusOr<ViewTransform> view = ViewTransform::Create(camera, 16, 9, size);
    if (!view.ok()) return false;
    for (int c = 0; c < 8; ++c) {
      const std::optional<Pixel> p = view->Project({(c & 1) ? size[0] : 0.0f,
                                                    (c & 2) ? size[1] : 0.0f,
                                                    (c & 4) ? size[2] : 0.0f});
      if (!p.has_value() || p->x < 0.3f || p->x > 15.7f || p->y < 0.2f || p->y > 8.8f) {
        return false;
      }
    }
    return true;
  };
  float lo = 1.0f;
  float hi = 64.0f;
  if (!fits(hi)) return camera;
  for (int i = 0; i < 40; ++i) {
    const float mid = 0.5f * (lo + hi);
    (fits(mid) ? hi : lo) = mid;
  }
  fits(hi);
  return camera;
}

absl::Status WritePng(const Image& image, const std::string& path) {
  const uint64_t expected = uint64_t{static_cast<uint32_t>(std::max(image.width, 0))} *
                            static_cast<uint32_t>(std::max(image.height, 0)) * 4;
  if (image.width < 1 || image.height < 1 || image.rgba.size() != expected) {
    return absl::InvalidArgumentError(absl::StrCat("image: ", image.width, "x", image.height,
                                                   " with ", image.rgba.size(),
                                                   " bytes (expected width * height * 4)"));
  }
  return image::WritePngFile({image.width, image.height, image::PixelFormat::kRgba, image.rgba},
                             path);
}

}  // namespace smoke::render
