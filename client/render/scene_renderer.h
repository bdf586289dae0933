// SceneRenderer: draws one frame of a room's smoke into an RGBA image, offscreen, on a headless
// EGL + OpenGL ES 3.1 context (a hardware GPU, or Mesa's llvmpipe where there is none).
//
//   absl::StatusOr<std::unique_ptr<SceneRenderer>> renderer = SceneRenderer::Create({});
//   SceneInput scene;
//   scene.room_size_m = {8.0f, 3.0f, 6.0f};
//   scene.grid = &decoded_grid;                    // codec::GridDecoder output, or nullptr
//   scene.particles = &decoded_particles;          // codec::ParticleDecoder output, or nullptr
//   absl::StatusOr<Image> image = (*renderer)->Render(scene, DefaultCamera(scene.room_size_m));
//   RETURN_IF_ERROR(WritePng(*image, "frame.png"));
//
// Room frame: metres, y up, origin at a floor corner, the interior is [0, room_size_m] on each
// axis (x and z horizontal). What is drawn, back to front: the room's floor (with a 1 m grid) and
// walls, lightly shaded grey; the density grid as a volume, ray-marched through a 3D texture with
// front-to-back compositing (absorption from density / full_density, early exit once opaque);
// the particles as soft round billboards, tinted by heat (cool grey to warm orange), depth-tested
// against the room and blended over the volume. A grid is placed by its geometry: lod and region
// of interest (codec::GridGeometry) map its coded cells back onto the room. Rendering is
// described in docs/render.md.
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
// non-finite positions; ResourceExhausted when the grid exceeds the device's 3D texture size or
// GPU memory runs out; Unavailable when the context is lost. An empty scene (no grid, no
// particles) renders the room alone. A failed Render leaves the renderer usable.
//
// Thread-safety: a SceneRenderer is thread-compatible (one thread at a time); its context is
// made current on the calling thread for each Render(). Separate renderers may run in parallel.
#ifndef SMOKE_CLIENT_RENDER_SCENE_RENDERER_H_
#define SMOKE_CLIENT_RENDER_SCENE_RENDERER_H_

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "codec/grid_codec.h"
#include "codec/particle_codec.h"

namespace smoke::render {

inline constexpr int kMaxImageSize = 8192;  // pixels per side

struct Camera {
  std::array<float, 3> eye_m;  // room frame
  std::array<float, 3> target_m;  // the point at the image centre
  float vertical_fov_deg = 60.0f;
};

// A view of the whole room from just inside its upper (x = 0, z = 0) corner, looking at the far
// floor's diagonal so that floor, walls and ceiling layer are all in view.
Camera DefaultCamera(const std::array<float, 3>& room_size_m);

struct RenderSettings {
  int width = 640;  // pixels, [1, kMaxImageSize]
  int height = 360;
  bool particles = true;  // draw the particle billboards
  bool volume = true;  // ray-march the density grid
  // Particles per cell drawn fully opaque-ish (the model's rho0): smoke at this density keeps
  // exp(-extinction_per_m) of the light per metre of view ray.
  float full_density = 8.0f;
  // Extinction per metre at full_density; 2 makes a 1 m layer at rho0 keep 14 % of the light.
  float extinction_per_m = 2.0f;
  float particle_radius_m = 0.05f;  // billboard radius
  float particle_opacity = 0.35f;  // alpha at a billboard's centre, (0, 1]
};

struct SceneInput {
  std::array<float, 3> room_size_m{};
  const codec::DecodedGrid* grid = nullptr;  // nullptr: no volume
  const codec::DecodedParticles* particles = nullptr;  // nullptr: no particles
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
