// ViewTransform: a Camera (camera.h) turned into the matrices the renderer draws with,
// and the projection of room points to image pixels, so that callers (tests, tools placing
// labels) can find where a point of the room lands in a rendered image.
//
//   absl::StatusOr<ViewTransform> view = ViewTransform::Create(camera, 640, 360, room_size_m);
//   std::optional<Pixel> p = view->Project({4.0f, 2.8f, 3.0f});   // nullopt: behind the camera
//
// Conventions: room frame in metres, y up; right-handed view looking along -z with y up (the
// world's y, or -z when the camera looks straight up or down); OpenGL clip space (z in [-w, w]).
// Pixels: x to the right and y downwards from the image's top-left corner, pixel (i, j) covering
// [i, i + 1) x [j, j + 1), as Image stores its rows. The near and far planes enclose the whole
// room from the eye.
//
// Errors (Create): InvalidArgument for a non-finite camera, eye == target, a field of view
// outside (0, 180) degrees, a width or height outside [1, kMaxImageSize], or a room size that is
// not finite and positive. A plain value; thread-compatible.
#ifndef SMOKE_CLIENT_RENDER_VIEW_TRANSFORM_H_
#define SMOKE_CLIENT_RENDER_VIEW_TRANSFORM_H_

#include <array>
#include <optional>

#include "absl/status/statusor.h"
#include "client/render/camera.h"
#include "client/render/scene_renderer.h"

namespace smoke::render {

using Vec3 = std::array<float, 3>;
using Mat4 = std::array<float, 16>;  // column-major, as GLSL

struct Pixel {
  float x = 0.0f;  // from the left edge, pixels
  float y = 0.0f;  // from the top edge, pixels
  float depth = 0.0f;  // window depth in [0, 1] (0 at the near plane)
};

class ViewTransform {
 public:
  static absl::StatusOr<ViewTransform> Create(const Camera& camera, int width, int height,
                                              const Vec3& room_size_m);

  // Where `point_m` lands in the image; nullopt when it is behind the eye or outside the near
  // and far planes. The pixel may lie outside the image (outside the field of view).
  std::optional<Pixel> Project(const Vec3& point_m) const;
  // Distance of `point_m` in front of the eye along the view direction (negative behind it).
  float ViewDepth(const Vec3& point_m) const;

  const Mat4& view_projection() const { return view_projection_; }
  const Mat4& inverse_view_projection() const { return inverse_view_projection_; }
  const Vec3& eye() const { return eye_; }
  const Vec3& forward() const { return forward_; }
  const Vec3& right() const { return right_; }
  const Vec3& up() const { return up_; }
  float near_m() const { return near_m_; }
  float far_m() const { return far_m_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  ViewTransform() = default;

  int width_ = 0;
  int height_ = 0;
  Vec3 eye_{};
  Vec3 forward_{};
  Vec3 right_{};
  Vec3 up_{};
  float near_m_ = 0.0f;
  float far_m_ = 0.0f;
  Mat4 view_projection_{};
  Mat4 inverse_view_projection_{};
};

}  // namespace smoke::render

#endif  // SMOKE_CLIENT_RENDER_VIEW_TRANSFORM_H_
