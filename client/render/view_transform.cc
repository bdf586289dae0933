#include "client/render/view_transform.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"

namespace smoke::render {
namespace {

using Mat4d = std::array<double, 16>;

double Dot(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
std::array<double, 3> Cross(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
std::array<double, 3> Normalized(const std::array<double, 3>& a) {
  const double n = std::sqrt(Dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}

// Column-major product a * b.
Mat4d Multiply(const Mat4d& a, const Mat4d& b) {
  Mat4d out{};
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      double sum = 0.0;
      for (int k = 0; k < 4; ++k) sum += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = sum;
    }
  }
  return out;
}

// The inverse of an invertible 4x4 matrix (cofactor expansion).
Mat4d Inverse(const Mat4d& m) {
  Mat4d inv{};
  inv[0] = m[5] * m[10] * m[15] - m[5] * m[11] * m[14] - m[9] * m[6] * m[15] +
           m[9] * m[7] * m[14] + m[13] * m[6] * m[11] - m[13] * m[7] * m[10];
  inv[4] = -m[4] * m[10] * m[15] + m[4] * m[11] * m[14] + m[8] * m[6] * m[15] -
           m[8] * m[7] * m[14] - m[12] * m[6] * m[11] + m[12] * m[7] * m[10];
  inv[8] = m[4] * m[9] * m[15] - m[4] * m[11] * m[13] - m[8] * m[5] * m[15] +
           m[8] * m[7] * m[13] + m[12] * m[5] * m[11] - m[12] * m[7] * m[9];
  inv[12] = -m[4] * m[9] * m[14] + m[4] * m[10] * m[13] + m[8] * m[5] * m[14] -
            m[8] * m[6] * m[13] - m[12] * m[5] * m[10] + m[12] * m[6] * m[9];
  inv[1] = -m[1] * m[10] * m[15] + m[1] * m[11] * m[14] + m[9] * m[2] * m[15] -
           m[9] * m[3] * m[14] - m[13] * m[2] * m[11] + m[13] * m[3] * m[10];
  inv[5] = m[0] * m[10] * m[15] - m[0] * m[11] * m[14] - m[8] * m[2] * m[15] +
           m[8] * m[3] * m[14] + m[12] * m[2] * m[11] - m[12] * m[3] * m[10];
  inv[9] = -m[0] * m[9] * m[15] + m[0] * m[11] * m[13] + m[8] * m[1] * m[15] -
           m[8] * m[3] * m[13] - m[12] * m[1] * m[11] + m[12] * m[3] * m[9];
  inv[13] = m[0] * m[9] * m[14] - m[0] * m[10] * m[13] - m[8] * m[1] * m[14] +
            m[8] * m[2] * m[13] + m[12] * m[1] * m[10] - m[12] * m[2] * m[9];
  inv[2] = m[1] * m[6] * m[15] - m[1] * m[7] * m[14] - m[5] * m[2] * m[15] +
           m[5] * m[3] * m[14] + m[13] * m[2] * m[7] - m[13] * m[3] * m[6];
  inv[6] = -m[0] * m[6] * m[15] + m[0] * m[7] * m[14] + m[4] * m[2] * m[15] -
           m[4] * m[3] * m[14] - m[12] * m[2] * m[7] + m[12] * m[3] * m[6];
  inv[10] = m[0] * m[5] * m[15] - m[0] * m[7] * m[13] - m[4] * m[1] * m[15] +
            m[4] * m[3] * m[13] + m[12] * m[1] * m[7] - m[12] * m[3] * m[5];
  inv[14] = -m[0] * m[5] * m[14] + m[0] * m[6] * m[13] + m[4] * m[1] * m[14] -
            m[4] * m[2] * m[13] - m[12] * m[1] * m[6] + m[12] * m[2] * m[5];
  inv[3] = -m[1] * m[6] * m[11] + m[1] * m[7] * m[10] + m[5] * m[2] * m[11] -
           m[5] * m[3] * m[10] - m[9] * m[2] * m[7] + m[9] * m[3] * m[6];
  inv[7] = m[0] * m[6] * m[11] - m[0] * m[7] * m[10] - m[4] * m[2] * m[11] +
           m[4] * m[3] * m[10] + m[8] * m[2] * m[7] - m[8] * m[3] * m[6];
  inv[11] = -m[0] * m[5] * m[11] + m[0] * m[7] * m[9] + m[4] * m[1] * m[11] -
            m[4] * m[3] * m[9] - m[8] * m[1] * m[7] + m[8] * m[3] * m[5];
  inv[15] = m[0] * m[5] * m[10] - m[0] * m[6] * m[9] - m[4] * m[1] * m[10] +
            m[4] * m[2] * m[9] + m[8] * m[1] * m[6] - m[8] * m[2] * m[5];
  const double det = m[0] * inv[0] + m[1] * inv[4] + m[2] * inv[8] + m[3] * inv[12];
  for (double& v : inv) v /= det;
  return inv;
}

Mat4 ToFloat(const Mat4d& m) {
  Mat4 out{};
  for (size_t i = 0; i < 16; ++i) out[i] = static_cast<float>(m[i]);
  return out;
}

std::array<double, 3> ToDouble(const Vec3& v) {
  return {static_cast<double>(v[0]), static_cast<double>(v[1]), static_cast<double>(v[2])};
}

bool Finite(const Vec3& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

}  // namespace

absl::StatusOr<ViewTransform> ViewTransform::Create(const Camera& camera, int width, int height,
                                                    const Vec3& room_size_m) {
  if (width < 1 || width > kMaxImageSize || height < 1 || height > kMaxImageSize) {
    return absl::InvalidArgumentError(absl::StrCat("image size ", width, "x", height,
                                                   ": each side must be in [1, ", kMaxImageSize,
                                                   "]"));
  }
  if (!Finite(camera.eye_m) || !Finite(camera.target_m) ||
      !std::isfinite(camera.vertical_fov_deg)) {
    return absl::InvalidArgumentError(
        "camera: eye_m, target_m and vertical_fov_deg must be finite");
  }
  if (!(camera.vertical_fov_deg > 0.0f && camera.vertical_fov_deg < 180.0f)) {
    return absl::InvalidArgumentError(absl::StrCat("camera.vertical_fov_deg: ",
                                                   camera.vertical_fov_deg,
                                                   " is outside (0, 180) degrees"));
  }
  if (!Finite(room_size_m) || !(room_size_m[0] > 0.0f && room_size_m[1] > 0.0f &&
                                room_size_m[2] > 0.0f)) {
    return absl::InvalidArgumentError(absl::StrCat("room_size_m: (", room_size_m[0], ", ",
                                                   room_size_m[1], ", ", room_size_m[2],
                                                   ") must be finite and positive"));
  }
  const std::array<double, 3> eye = ToDouble(camera.eye_m);
  const std::array<double, 3> target = ToDouble(camera.target_m);
  const std::array<double, 3> to_target = {target[0] - eye[0], target[1] - eye[1],
                                           target[2] - eye[2]};
  const double distance = std::sqrt(Dot(to_target, to_target));
  if (!(distance > 1e-6)) {
    return absl::InvalidArgumentError("camera: eye_m and target_m coincide");
  }
  const std::array<double, 3> forward = Normalized(to_target);
  // World up, unless the camera looks (nearly) straight up or down.
  std::array<double, 3> world_up = {0.0, 1.0, 0.0};
  if (std::abs(forward[1]) > 0.999) world_up = {0.0, 0.0, forward[1] > 0.0 ? 1.0 : -1.0};
  const std::array<double, 3> right = Normalized(Cross(forward, world_up));
  const std::array<double, 3> up = Cross(right, forward);

  // Near and far planes around the room's farthest corner from the eye.
  double farthest = 0.0;
  for (int c = 0; c < 8; ++c) {
    const std::array<double, 3> corner = ToDouble({(c & 1) ? room_size_m[0] : 0.0f,
                                                   (c & 2) ? room_size_m[1] : 0.0f,
                                                   (c & 4) ? room_size_m[2] : 0.0f});
    const std::array<double, 3> d = {corner[0] - eye[0], corner[1] - eye[1], corner[2] - eye[2]};
    farthest = std::max(farthest, std::sqrt(Dot(d, d)));
  }
  const double far_m = farthest * 1.05 + 0.5;
  const double near_m = std::clamp(far_m * 1e-4, 0.005, 0.05);

  Mat4d view{};  // rows: right, up, -forward; column-major storage
  view[0] = right[0];
  view[4] = right[1];
  view[8] = right[2];
  view[1] = up[0];
  view[5] = up[1];
  view[9] = up[2];
  view[2] = -forward[0];
  view[6] = -forward[1];
  view[10] = -forward[2];
  view[12] = -Dot(right, eye);
  view[13] = -Dot(up, eye);
  view[14] = Dot(forward, eye);
  view[15] = 1.0;
  const double fov_rad = static_cast<double>(camera.vertical_fov_deg) * std::numbers::pi / 180.0;
  const double f = 1.0 / std::tan(fov_rad / 2.0);
  const double aspect = static_cast<double>(width) / height;
  Mat4d projection{};
  projection[0] = f / aspect;
  projection[5] = f;
  projection[10] = (far_m + near_m) / (near_m - far_m);
  projection[11] = -1.0;
  projection[14] = 2.0 * far_m * near_m / (near_m - far_m);

  ViewTransform out;
  out.width_ = width;
  out.height_ = height;
  out.eye_ = camera.eye_m;
  out.forward_ = {static_cast<float>(forward[0]), static_cast<float>(forward[1]),
                  static_cast<float>(forward[2])};
  out.right_ = {static_cast<float>(right[0]), static_cast<float>(right[1]),
                static_cast<float>(right[2])};
  out.up_ = {static_cast<float>(up[0]), static_cast<float>(up[1]), static_cast<float>(up[2])};
  out.near_m_ = static_cast<float>(near_m);
  out.far_m_ = static_cast<float>(far_m);
  const Mat4d view_projection = Multiply(projection, view);
  out.view_projection_ = ToFloat(view_projection);
  out.inverse_view_projection_ = ToFloat(Inverse(view_projection));
  return out;
}

float ViewTransform::ViewDepth(const Vec3& point_m) const {
  return (point_m[0] - eye_[0]) * forward_[0] + (point_m[1] - eye_[1]) * forward_[1] +
         (point_m[2] - eye_[2]) * forward_[2];
}

std::optional<Pixel> ViewTransform::Project(const Vec3& point_m) const {
  const Mat4& m = view_projection_;
  double clip[4];
  for (int r = 0; r < 4; ++r) {
    const auto at = [&m](int i) { return static_cast<double>(m[static_cast<size_t>(i)]); };
    clip[r] = at(r) * static_cast<double>(point_m[0]) +
              at(4 + r) * static_cast<double>(point_m[1]) +
              at(8 + r) * static_cast<double>(point_m[2]) + at(12 + r);
  }
  if (!(clip[3] > 0.0)) return std::nullopt;
  const double ndc_z = clip[2] / clip[3];
  if (ndc_z < -1.0 || ndc_z > 1.0) return std::nullopt;
  const double ndc_x = clip[0] / clip[3];
  const double ndc_y = clip[1] / clip[3];
  Pixel p;
  p.x = static_cast<float>((ndc_x + 1.0) * 0.5 * width_);
  p.y = static_cast<float>((1.0 - ndc_y) * 0.5 * height_);
  p.depth = static_cast<float>((ndc_z + 1.0) * 0.5);
  return p;
}

}  // namespace smoke::render
