#include "client/render/scene_renderer.h"

#include <GLES3/gl31.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/render/building_mesh.h"
#include "client/render/gl_object.h"
#include "client/render/render_program.h"
#include "client/render/scene_style.h"
#include "client/render/smoke_lighting.h"
#include "client/render/view_transform.h"
#include "gl/egl_context.h"
#include "gl/gl_status.h"
#include "image/png_encoder.h"
#include "shaders/render/render_bindings.h"

namespace smoke::render {
namespace {

using bindings::SceneUniforms;
static_assert(sizeof(SceneUniforms) == 2 * 64 + (13 + SMOKE_RENDER_MATERIALS) * 16,
              "std140 layout of SceneUniforms");
static_assert(static_cast<int>(CellKind::kFloor) == SMOKE_RENDER_MATERIAL_FLOOR);
static_assert(static_cast<int>(CellKind::kVent) < SMOKE_RENDER_MATERIAL_OUTLINE);
static_assert(sizeof(bindings::vec4) == 16 && sizeof(bindings::mat4) == 64);

constexpr float kBackground[4] = {0.10f, 0.11f, 0.13f, 1.0f};
constexpr int kMaxRoomSizeM = 100000;

bindings::vec4 V4(const Vec3& v, float w) { return {v[0], v[1], v[2], w}; }

bindings::mat4 M4(const Mat4& m) {
  bindings::mat4 out{};
  std::copy(m.begin(), m.end(), out.m);
  return out;
}

// A vertex of the building pass: position and material * 8 + face (render_bindings.h).
struct BuildingVertex {
  float x, y, z, code;
};
static_assert(sizeof(BuildingVertex) == 16);

float CodeOf(int material, int face) { return static_cast<float>(material * 8 + face); }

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

// The building's faces as indexed triangles, each quad wound counter-clockwise seen from the
// side its normal points to (the side back-face culling keeps).
void AppendQuad(const BuildingQuad& q, std::vector<BuildingVertex>* vertices,
                std::vector<uint32_t>* indices) {
  const int face = static_cast<int>(q.face);
  const auto a = static_cast<size_t>(face / 2);
  const size_t ua = (a + 1) % 3;
  const size_t va = (a + 2) % 3;
  const bool positive = face % 2 == 1;
  // (u, v) corners: counter-clockwise about +normal when positive, the mirror order otherwise.
  const int corners[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const auto base = static_cast<uint32_t>(vertices->size());
  const float code = CodeOf(static_cast<int>(q.kind), face);
  for (int c = 0; c < 4; ++c) {
    const int* uv = corners[positive ? c : (4 - c) % 4];
    std::array<float, 3> p{};
    p[a] = q.min_m[a];
    p[ua] = uv[0] == 0 ? q.min_m[ua] : q.max_m[ua];
    p[va] = uv[1] == 0 ? q.min_m[va] : q.max_m[va];
    vertices->push_back({p[0], p[1], p[2], code});
  }
  for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) indices->push_back(base + i);
}

// The 12 edges of each open opening's box, as line-list vertices.
std::vector<BuildingVertex> OutlineVertices(const BuildingMask& mask) {
  std::vector<BuildingVertex> out;
  const float code = CodeOf(SMOKE_RENDER_MATERIAL_OUTLINE, 0);
  for (const BuildingOpening& o : mask.openings()) {
    if (!o.open) continue;
    const auto corner = [&](int c) {
      return BuildingVertex{(c & 1) ? o.max_m[0] : o.min_m[0], (c & 2) ? o.max_m[1] : o.min_m[1],
                            (c & 4) ? o.max_m[2] : o.min_m[2], code};
    };
    for (int c = 0; c < 8; ++c) {
      for (int bit : {1, 2, 4}) {
        if ((c & bit) != 0) continue;  // each edge once, from its lower corner
        out.push_back(corner(c));
        out.push_back(corner(c | bit));
      }
    }
  }
  return out;
}

// A vertex array over one buffer of BuildingVertex at SMOKE_RENDER_ATTR_BUILDING, with an index
// buffer bound when `index_buffer` is not 0.
void DescribeBuildingVertices(GLuint vao, GLuint vertex_buffer, GLuint index_buffer) {
  glBindVertexArray(vao);
  glBindBuffer(GL_ARRAY_BUFFER, vertex_buffer);
  glEnableVertexAttribArray(SMOKE_RENDER_ATTR_BUILDING);
  glVertexAttribPointer(SMOKE_RENDER_ATTR_BUILDING, 4, GL_FLOAT, GL_FALSE,
                        sizeof(BuildingVertex), nullptr);
  if (index_buffer != 0) glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_buffer);
  glBindVertexArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

void FillStyle(SceneUniforms* u) {
  u->light_toward = V4(LightToward(), kAmbient);
  u->thin_smoke = V4(kThinSmoke, kSootDarkening);
  u->dense_smoke = V4(kDenseSmoke, kSmokeAmbient);
  u->particle_flags.y = kPuffCoolGrey;
  u->particle_flags.z = kPuffHotGrey;
  for (int m = 0; m < SMOKE_RENDER_MATERIAL_OUTLINE; ++m) {
    u->materials[m] = V4(MaterialAlbedo(static_cast<CellKind>(m)), 0.0f);
  }
  u->materials[SMOKE_RENDER_MATERIAL_OUTLINE] = V4(kOpenOutline, 0.0f);
}

// Everything a renderer holds; SceneRenderer::State is this, so the stages below can take it.
struct RendererState {
  RenderSettings settings;
  std::unique_ptr<gl::EglContext> context;
  RenderProgram building_program;
  RenderProgram outline_program;
  RenderProgram particle_depth_program;
  RenderProgram particle_color_program;
  RenderProgram composite_program;
  GlObject empty_vao;  // for the draws that generate their vertices from gl_VertexID
  GlObject particle_vao;
  GlObject particle_buffer;
  size_t particle_buffer_bytes = 0;
  GlObject building_vao;
  GlObject building_vertices;
  GlObject building_indices;
  GLsizei building_index_count = 0;
  GlObject outline_vao;
  GlObject outline_vertices;
  GLsizei outline_vertex_count = 0;
  std::optional<BuildingMask> drawn_building;  // what the building buffers hold
  float line_width = 1.0f;
  GlObject uniforms;
  GlObject room_color;
  GlObject room_depth;
  GlObject particle_color;
  GlObject particle_depth;
  GlObject density;  // 3D, RG16F: density / full_density, light
  std::array<int, 3> density_size = {0, 0, 0};
  GlObject final_color;  // renderbuffer
  GlObject room_fbo;
  GlObject particle_depth_fbo;
  GlObject particle_color_fbo;
  GlObject final_fbo;
  GLint max_3d_texture_size = 0;
  // Scratch, reused from frame to frame.
  std::vector<float> densities;
  std::vector<float> light;
  std::vector<float> texels;
  std::vector<uint32_t> order;
  std::vector<float> depths;
  std::vector<float> instances;

  ~RendererState() {
    // GL objects are deleted by their members' destructors, which need the context current;
    // members are destroyed in reverse order, so the context (declared first) goes last.
    if (context != nullptr) (void)context->MakeCurrent();
  }
};

using State = RendererState;

absl::Status LoadPrograms(State& s) {
  struct Spec {
    RenderProgram* program;
    const char* vertex;
    const char* fragment;
    std::vector<std::string> defines;
  };
  const Spec specs[] = {
      {&s.building_program, "render/room.vert", "render/room.frag", {}},
      {&s.outline_program, "render/room.vert", "render/room.frag", {"SMOKE_ROOM_LINES"}},
      {&s.particle_depth_program, "render/particle.vert", "render/particle.frag",
       {"SMOKE_PARTICLE_DEPTH_ONLY"}},
      {&s.particle_color_program, "render/particle.vert", "render/particle.frag", {}},
      {&s.composite_program, "render/composite.vert", "render/composite.frag", {}},
  };
  for (const Spec& spec : specs) {
    absl::StatusOr<RenderProgram> program =
        RenderProgram::Load(spec.vertex, spec.fragment, spec.defines);
    if (!program.ok()) return program.status();
    *spec.program = *std::move(program);
  }
  return absl::OkStatus();
}

void CreateVertexArrays(State& s) {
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

  s.building_vao = GlObject::Create(GlKind::kVertexArray);
  s.building_vertices = GlObject::Create(GlKind::kBuffer);
  s.building_indices = GlObject::Create(GlKind::kBuffer);
  DescribeBuildingVertices(s.building_vao.id(), s.building_vertices.id(), s.building_indices.id());
  s.outline_vao = GlObject::Create(GlKind::kVertexArray);
  s.outline_vertices = GlObject::Create(GlKind::kBuffer);
  DescribeBuildingVertices(s.outline_vao.id(), s.outline_vertices.id(), 0);

  GLfloat widths[2] = {1.0f, 1.0f};
  glGetFloatv(GL_ALIASED_LINE_WIDTH_RANGE, widths);
  s.line_width = std::clamp(2.0f, widths[0], std::max(widths[0], widths[1]));
}

absl::Status CreateTargets(State& s) {
  const int w = s.settings.width;
  const int h = s.settings.height;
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

  struct Spec {
    GlObject* fbo;
    GLuint color;
    bool renderbuffer;
    GLuint depth;
    const char* name;
  };
  const Spec specs[] = {
      {&s.room_fbo, s.room_color.id(), false, s.room_depth.id(), "room"},
      {&s.particle_depth_fbo, 0, false, s.particle_depth.id(), "particle depth"},
      {&s.particle_color_fbo, s.particle_color.id(), false, 0, "particle colour"},
      {&s.final_fbo, s.final_color.id(), true, 0, "final"},
  };
  for (const Spec& spec : specs) {
    absl::StatusOr<GlObject> fbo =
        Framebuffer(spec.color, spec.renderbuffer, spec.depth, spec.name);
    if (!fbo.ok()) return fbo.status();
    *spec.fbo = *std::move(fbo);
  }
  return absl::OkStatus();
}

absl::Status CheckImageLimit(const RenderSettings& settings) {
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  GLint max_texture = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture);
  max_size = std::min(max_size, max_texture);
  if (settings.width > max_size || settings.height > max_size) {
    return absl::InvalidArgumentError(absl::StrCat("render settings: image size ", settings.width,
                                                   "x", settings.height,
                                                   " exceeds this device's limit of ", max_size));
  }
  return absl::OkStatus();
}

// A new RG16F 3D texture of `size`, linear filtering, clamped at the edges.
void AllocateDensity(State& s, const std::array<int, 3>& size, GLint filter) {
  // Texture storage is immutable: a new geometry takes a new texture.
  s.density = GlObject::Create(GlKind::kTexture);
  glBindTexture(GL_TEXTURE_3D, s.density.id());
  glTexStorage3D(GL_TEXTURE_3D, 1, GL_RG16F, size[0], size[1], size[2]);
  glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, filter);
  glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, filter);
  glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
  s.density_size = size;
}

// The density texture: density / full_density and the light reaching each coded cell.
absl::Status UploadVolume(State& s, const codec::DecodedGrid& grid, const Vec3& room,
                          VolumeBoxes* boxes) {
  const codec::GridGeometry& g = grid.geometry;
  for (int a = 0; a < 3; ++a) {
    if (g.size[static_cast<size_t>(a)] > s.max_3d_texture_size) {
      return absl::ResourceExhaustedError(absl::StrCat(
          "grid: ", g.size[static_cast<size_t>(a)], " coded cells on axis ", a,
          " exceed this device's 3D texture size ", s.max_3d_texture_size,
          " (send a coarser lod or a smaller region)"));
    }
  }
  *boxes = BoxesOf(g, room);
  grid.FillDensity(&s.densities);
  const float scale = 1.0f / s.settings.full_density;
  for (float& d : s.densities) d *= scale;
  const std::array<int, 3> size = {g.size[0], g.size[1], g.size[2]};
  LightThroughSmoke(s.densities, size, static_cast<float>(g.cell_size_m * g.factor()),
                    LightToward(), s.settings.extinction_per_m, &s.light);
  s.texels.resize(s.densities.size() * 2);
  for (size_t i = 0; i < s.densities.size(); ++i) {
    s.texels[2 * i] = s.densities[i];
    s.texels[2 * i + 1] = s.light[i];
  }
  glActiveTexture(GL_TEXTURE0 + SMOKE_RENDER_TEX_DENSITY);
  if (size != s.density_size) AllocateDensity(s, size, GL_LINEAR);
  glBindTexture(GL_TEXTURE_3D, s.density.id());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, size[0], size[1], size[2], GL_RG, GL_FLOAT,
                  s.texels.data());
  return gl::CheckGl("uploading the density grid");
}

// The sampler must be complete even when the march is off: one clear, fully lit texel.
void EnsureDensityTexture(State& s) {
  glActiveTexture(GL_TEXTURE0 + SMOKE_RENDER_TEX_DENSITY);
  if (s.density_size[0] == 0) {
    AllocateDensity(s, {1, 1, 1}, GL_NEAREST);
    const float clear[2] = {0.0f, 1.0f};
    glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, 1, 1, 1, GL_RG, GL_FLOAT, clear);
  }
  glBindTexture(GL_TEXTURE_3D, s.density.id());
}

// Particles, sorted back to front for "over" blending.
absl::Status UploadParticles(State& s, const codec::DecodedParticles& p, size_t count,
                             const ViewTransform& view) {
  s.depths.resize(count);
  for (size_t i = 0; i < count; ++i) s.depths[i] = view.ViewDepth({p.x[i], p.y[i], p.z[i]});
  s.order.resize(count);
  std::iota(s.order.begin(), s.order.end(), 0u);
  std::sort(s.order.begin(), s.order.end(),
            [&](uint32_t a, uint32_t b) { return s.depths[a] > s.depths[b]; });
  s.instances.resize(count * 4);
  for (size_t i = 0; i < count; ++i) {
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
  return gl::CheckGl("uploading the particles");
}

// The building's faces and outlines, rebuilt only when the mask differs from the one drawn last.
absl::Status UploadBuilding(State& s, const BuildingMask& mask) {
  if (s.drawn_building.has_value() && *s.drawn_building == mask) return absl::OkStatus();
  s.drawn_building.reset();
  const std::vector<BuildingQuad> quads = ExposedFaces(mask);
  if (quads.size() > kMaxBuildingQuads) {
    return absl::ResourceExhaustedError(absl::StrCat("building: ", quads.size(),
                                                     " faces to draw exceed the renderer's ",
                                                     kMaxBuildingQuads));
  }
  std::vector<BuildingVertex> vertices;
  std::vector<uint32_t> indices;
  vertices.reserve(quads.size() * 4);
  indices.reserve(quads.size() * 6);
  for (const BuildingQuad& q : quads) AppendQuad(q, &vertices, &indices);
  glBindBuffer(GL_ARRAY_BUFFER, s.building_vertices.id());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(BuildingVertex)),
               vertices.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, s.building_indices.id());
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(uint32_t)),
               indices.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
  s.building_index_count = static_cast<GLsizei>(indices.size());
  const std::vector<BuildingVertex> outline = OutlineVertices(mask);
  glBindBuffer(GL_ARRAY_BUFFER, s.outline_vertices.id());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(outline.size() * sizeof(BuildingVertex)),
               outline.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  s.outline_vertex_count = static_cast<GLsizei>(outline.size());
  SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl("uploading the building"));
  s.drawn_building = mask;
  return absl::OkStatus();
}

void WriteUniforms(State& s, const ViewTransform& view, const Vec3& room,
                   const VolumeBoxes& boxes, bool volume, bool particles) {
  const RenderSettings& settings = s.settings;
  SceneUniforms u{};
  u.view_projection = M4(view.view_projection());
  u.inverse_view_projection = M4(view.inverse_view_projection());
  u.eye_m = V4(view.eye(), 1.0f);
  u.room_size_m = V4(room, 0.0f);
  u.camera_right = V4(view.right(), settings.particle_radius_m);
  u.camera_up = V4(view.up(), settings.particle_opacity);
  u.volume_texture_min_m = V4(boxes.texture_min_m, volume ? 1.0f : 0.0f);
  u.volume_texture_size_m = V4(boxes.texture_size_m, 0.0f);
  u.volume_clip_min_m = V4(boxes.clip_min_m, boxes.step_m);
  u.volume_clip_max_m = V4(boxes.clip_max_m, settings.extinction_per_m);
  const float w = static_cast<float>(settings.width);
  const float h = static_cast<float>(settings.height);
  u.viewport = {w, h, 1.0f / w, 1.0f / h};
  FillStyle(&u);
  u.particle_flags.x = particles ? 1.0f : 0.0f;
  glBindBuffer(GL_UNIFORM_BUFFER, s.uniforms.id());
  glBufferSubData(GL_UNIFORM_BUFFER, 0, sizeof(u), &u);
  glBindBuffer(GL_UNIFORM_BUFFER, 0);
  glBindBufferBase(GL_UNIFORM_BUFFER, SMOKE_RENDER_UBO_SCENE, s.uniforms.id());
}

// 1. The building: colour and depth; back faces culled (the cut-away), then the outlines.
absl::Status DrawBuilding(State& s) {
  glBindFramebuffer(GL_FRAMEBUFFER, s.room_fbo.id());
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDepthMask(GL_TRUE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glClearColor(kBackground[0], kBackground[1], kBackground[2], kBackground[3]);
  glClearDepthf(1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glUseProgram(s.building_program.id());
  glBindVertexArray(s.building_vao.id());
  glDrawElements(GL_TRIANGLES, s.building_index_count, GL_UNSIGNED_INT, nullptr);
  glDisable(GL_CULL_FACE);
  if (s.outline_vertex_count > 0) {
    glLineWidth(s.line_width);
    glUseProgram(s.outline_program.id());
    glBindVertexArray(s.outline_vao.id());
    glDrawArrays(GL_LINES, 0, s.outline_vertex_count);
  }
  return gl::CheckGl("drawing the building");
}

// 2. The particles' nearest depth, then their premultiplied colour, back to front.
absl::Status DrawParticles(State& s, size_t count) {
  glActiveTexture(GL_TEXTURE0 + SMOKE_RENDER_TEX_ROOM_DEPTH);
  glBindTexture(GL_TEXTURE_2D, s.room_depth.id());
  glBindFramebuffer(GL_FRAMEBUFFER, s.particle_depth_fbo.id());
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glClear(GL_DEPTH_BUFFER_BIT);
  glBindFramebuffer(GL_FRAMEBUFFER, s.particle_color_fbo.id());
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  if (count == 0) return absl::OkStatus();
  const auto instances = static_cast<GLsizei>(count);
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
  return gl::CheckGl("drawing the particles");
}

// 3. The volume march and the final composite.
absl::Status Composite(State& s) {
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
  return gl::CheckGl("compositing the frame");
}

absl::StatusOr<Image> ReadBack(State& s) {
  const RenderSettings& settings = s.settings;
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

absl::Status CheckScene(const SceneInput& scene) {
  const Vec3& room = scene.room_size_m;
  if (room[0] > kMaxRoomSizeM || room[1] > kMaxRoomSizeM || room[2] > kMaxRoomSizeM) {
    return absl::InvalidArgumentError(
        absl::StrCat("room_size_m: larger than ", kMaxRoomSizeM, " m"));
  }
  if (scene.grid != nullptr) SMOKE_GL_RETURN_IF_ERROR(CheckGrid(*scene.grid));
  if (scene.particles != nullptr) SMOKE_GL_RETURN_IF_ERROR(CheckParticles(*scene.particles));
  return absl::OkStatus();
}

}  // namespace

struct SceneRenderer::State : RendererState {};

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
  SMOKE_GL_RETURN_IF_ERROR(LoadPrograms(s));
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &s.max_3d_texture_size);
  SMOKE_GL_RETURN_IF_ERROR(CheckImageLimit(settings));
  CreateVertexArrays(s);
  s.uniforms = GlObject::Create(GlKind::kBuffer);
  glBindBuffer(GL_UNIFORM_BUFFER, s.uniforms.id());
  glBufferData(GL_UNIFORM_BUFFER, sizeof(SceneUniforms), nullptr, GL_DYNAMIC_DRAW);
  glBindBuffer(GL_UNIFORM_BUFFER, 0);
  SMOKE_GL_RETURN_IF_ERROR(CreateTargets(s));
  return std::unique_ptr<SceneRenderer>(new SceneRenderer(std::move(state)));
}

absl::StatusOr<Image> SceneRenderer::Render(const SceneInput& scene, const Camera& camera) {
  State& s = *state_;
  const RenderSettings& settings = s.settings;
  absl::StatusOr<ViewTransform> view =
      ViewTransform::Create(camera, settings.width, settings.height, scene.room_size_m);
  if (!view.ok()) return view.status();
  SMOKE_GL_RETURN_IF_ERROR(CheckScene(scene));
  const bool draw_volume = settings.volume && scene.grid != nullptr;
  const size_t particle_count =
      settings.particles && scene.particles != nullptr ? scene.particles->size() : 0;
  SMOKE_GL_RETURN_IF_ERROR(s.context->MakeCurrent());

  VolumeBoxes boxes{};
  if (draw_volume) {
    SMOKE_GL_RETURN_IF_ERROR(UploadVolume(s, *scene.grid, scene.room_size_m, &boxes));
  }
  EnsureDensityTexture(s);
  if (particle_count > 0) {
    SMOKE_GL_RETURN_IF_ERROR(UploadParticles(s, *scene.particles, particle_count, *view));
  }
  SMOKE_GL_RETURN_IF_ERROR(UploadBuilding(
      s, scene.building != nullptr ? *scene.building : BuildingMask::WholeRoom(scene.room_size_m)));
  WriteUniforms(s, *view, scene.room_size_m, boxes, draw_volume, particle_count > 0);

  glViewport(0, 0, settings.width, settings.height);
  glDisable(GL_BLEND);
  SMOKE_GL_RETURN_IF_ERROR(DrawBuilding(s));
  SMOKE_GL_RETURN_IF_ERROR(DrawParticles(s, particle_count));
  SMOKE_GL_RETURN_IF_ERROR(Composite(s));
  return ReadBack(s);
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
