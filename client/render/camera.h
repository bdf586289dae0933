// Camera: where the renderer looks from, the default view that frames a whole building, and the
// command-line form of a camera (smoke-client's --camera_eye, --camera_target, --fov_deg).
//
//   absl::StatusOr<CameraChoice> choice = ParseCameraChoice("12,9,-4", "", std::nullopt);
//   Camera camera = ResolveCamera(*choice, room_size_m, 16.0f / 9.0f);  // target: the default
//
// Room frame: metres, y up, the room's interior [0, room_size_m] (scene_renderer.h).
//
// Errors: ParseCameraChoice is InvalidArgument, naming the flag and the bad text, for a point
// that is not three finite comma-separated numbers, a field of view that is not finite or lies
// outside (0, 180) degrees, and an eye equal to the target when both are given. DefaultCamera and
// ResolveCamera cannot fail; a resolved camera whose one given point falls on the other's
// default is refused by SceneRenderer::Render (eye == target). Plain values and pure functions:
// thread-safe.
#ifndef SMOKE_CLIENT_RENDER_CAMERA_H_
#define SMOKE_CLIENT_RENDER_CAMERA_H_

#include <array>
#include <optional>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace smoke::render {

struct Camera {
  std::array<float, 3> eye_m;     // room frame
  std::array<float, 3> target_m;  // the point at the image centre
  float vertical_fov_deg = 60.0f;
};

inline constexpr float kDefaultFovDeg = 60.0f;

// A view of the whole building from above its (x = 0, z = 0) corner: 45 degrees round from both
// walls, 45 degrees down, aimed at the centre of the room's box (0.4 of its height), backed off
// until all eight corners of the box are inside an image of `aspect` (width / height) with a 2 %
// margin. Near hull walls and the ceiling face away from this eye, so the renderer's cut-away
// shows every space's floor.
Camera DefaultCamera(const std::array<float, 3>& room_size_m, float aspect = 16.0f / 9.0f,
                     float vertical_fov_deg = kDefaultFovDeg);

// What the command line says of the camera; each unset part comes from DefaultCamera.
struct CameraChoice {
  std::optional<std::array<float, 3>> eye_m;
  std::optional<std::array<float, 3>> target_m;
  std::optional<float> vertical_fov_deg;
};

// `eye` and `target`: "x,y,z" in metres, empty for unset; `fov_deg`: nullopt for unset.
absl::StatusOr<CameraChoice> ParseCameraChoice(absl::string_view eye, absl::string_view target,
                                               std::optional<double> fov_deg);

// The camera for a room: DefaultCamera(room_size_m, aspect, the chosen or default field of view)
// with the chosen eye and target put in place of its own.
Camera ResolveCamera(const CameraChoice& choice, const std::array<float, 3>& room_size_m,
                     float aspect);

}  // namespace smoke::render

#endif  // SMOKE_CLIENT_RENDER_CAMERA_H_
