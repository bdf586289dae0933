// SceneRenderer: draws one frame of a room's smoke into an RGBA image, offscreen, on a headless
// EGL + OpenGL ES 3.1 context (a hardware GPU, or Mesa's llvmpipe where there is none).
//
//   absl::StatusOr<std::unique_ptr<SceneRenderer>> renderer = SceneRenderer::Create({});
//   absl::StatusOr<BuildingMask> building = BuildingMask::FromRoomInfo(room_info);
//   SceneInput scene;
//   scene.room_size_m = {8.0f, 3.0f, 6.0f};
//   scene.grid = &decoded_grid;                    // codec::GridDecoder output, or nullptr
//   scene.particles = &decoded_particles;          // codec::ParticleDecoder output, or nullptr
//   scene.building = &*building;                   // or nullptr: the room box alone
//   absl::StatusOr<Image> image = (*renderer)->Render(scene, DefaultCamera(scene.room_size_m));
//   RETURN_IF_ERROR(WritePng(*image, "frame.png"));
//
// Room frame: metres, y up, origin at a floor corner, the interior is [0, room_size_m] on each
// axis (x and z horizontal). What is drawn: the building (building_mask.h: walls, obstacles,
// floor, ceiling and closed openings as filled panes) opaque and lit by one directional light
// plus ambient (scene_style.h), with back faces culled and the hull's outside never drawn, so
// that from outside the near walls and, from above, the ceiling drop away (the cut-away), and
// an outline round each open opening; the density grid as a volume, ray-marched through a 3D
// texture with front-to-back compositing (absorption from density / full_density; soot light
// grey where thin and near black where dense, lit by ambient plus the light that reaches it
// through the smoke above, smoke_lighting.h); the particles as small soft grey puffs (heat
// brightens them, never tints them), lit likewise, depth-tested against the building and
// blended over the volume. A grid is placed by its geometry: lod and region of interest
// (codec::GridGeometry) map its coded cells back onto the room. Rendering is described in
// docs/render.md.
//
// Ownership: Create() makes and owns its own EGL context and every GL object (RAII); Render()
// borrows the scene for the call only and returns an image the caller owns (rows top to bottom,
// 4 bytes per pixel, alpha always 255).
//
// Errors: Create() is Unavailable when no EGL display, GLES 3.1 context or required GL feature
// can be had; InvalidArgument for a width or height outside [1, kMaxImageSize] (or the device's
// limit), a full_density, extinction_per_m or particle_radius_m that is not finite and positive,
// or a particle_opacity outside (0, 1]. Render() is InvalidArgument for a room size that is not
// finite and positive, a camera with a non-finite component, eye == target or a field of view
// outside (0, 180) degrees, a grid whose values do not match its geometry (count, lod, region of
// interest) or are not finite and non-negative, and particle arrays of different lengths or
// non-finite positions; ResourceExhausted when the grid exceeds the device's 3D texture size, the
// building has more than kMaxBuildingQuads faces to draw or GPU memory runs out; Unavailable
// when the context is lost. An empty scene (no grid, no particles) renders the building (or the
// room box) alone. A failed Render leaves the renderer usable.
//
// Thread-safety: a SceneRenderer is thread-compatible (one thread at a time); its context is
// made current on the calling thread for each Render(). Separate renderers may run in parallel.
#ifndef SMOKE_CLIENT_RENDER_SCENE_RENDERER_H_
#define SMOKE_CLIENT_RENDER_SCENE_RENDERER_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/render/building_mask.h"
#include "client/render/camera.h"
#include "codec/grid_codec.h"
#include "codec/particle_codec.h"

namespace smoke::render {

inline constexpr int kMaxImageSize = 8192;  // pixels per side
inline constexpr size_t kMaxBuildingQuads = size_t{1} << 21;  // faces after merging

struct RenderSettings {
  int width = 640;  // pixels, [1, kMaxImageSize]
  int height = 360;
  bool particles = true;  // draw the particle puffs
  bool volume = true;  // ray-march the density grid
  // Particles per cell drawn fully opaque-ish (the model's rho0): smoke at this density keeps
  // exp(-extinction_per_m) of the light per metre of view ray.
  float full_density = 8.0f;
  // Extinction per metre at full_density; 2 makes a 1 m layer at rho0 keep 14 % of the light.
  float extinction_per_m = 2.0f;
  float particle_radius_m = 0.05f;  // puff radius
  float particle_opacity = 0.3f;  // alpha at a puff's centre, (0, 1]
};

struct SceneInput {
  std::array<float, 3> room_size_m{};
  const codec::DecodedGrid* grid = nullptr;  // nullptr: no volume
  const codec::DecodedParticles* particles = nullptr;  // nullptr: no particles
  // nullptr: the room box [0, room_size_m] as one space (BuildingMask::WholeRoom).
  const BuildingMask* building = nullptr;
};

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4 bytes, rows top to bottom
};

class SceneRenderer {
 public:
  // Makes the context, compiles the shaders and allocates the render targets at the settings'
  // size (fixed for the renderer's life).
  static absl::StatusOr<std::unique_ptr<SceneRenderer>> Create(const RenderSettings& settings);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // One frame of `scene` seen by `camera`, settings().width x settings().height pixels. Where a
  // room point lands in the image: ViewTransform (view_transform.h), same matrices.
  absl::StatusOr<Image> Render(const SceneInput& scene, const Camera& camera);

  const RenderSettings& settings() const;

 private:
  struct State;
  explicit SceneRenderer(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// Writes `image` as an 8-bit RGBA PNG. InvalidArgument when the image's size and pixel count
// disagree; NotFound / PermissionDenied / Internal when the file cannot be written (the message
// names the path).
absl::Status WritePng(const Image& image, const std::string& path);

}  // namespace smoke::render

#endif  // SMOKE_CLIENT_RENDER_SCENE_RENDERER_H_
