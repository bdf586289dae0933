#include "client/render/camera.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "client/render/view_transform.h"

namespace smoke::render {
namespace {

// The virtual image the default view is fitted in: its height in pixels, and the margin kept
// free on every side as a fraction of each side.
constexpr int kFitHeight = 900;
constexpr float kFitMargin = 0.02f;

// Whether every corner of the box [0, size] projects inside the image, margin included.
bool CornersFit(const Camera& camera, const Vec3& size, int width, int height) {
  absl::StatusOr<ViewTransform> view = ViewTransform::Create(camera, width, height, size);
  if (!view.ok()) return false;
  const float mx = kFitMargin * static_cast<float>(width);
  const float my = kFitMargin * static_cast<float>(height);
  for (int c = 0; c < 8; ++c) {
    const std::optional<Pixel> p = view->Project(
        {(c & 1) ? size[0] : 0.0f, (c & 2) ? size[1] : 0.0f, (c & 4) ? size[2] : 0.0f});
    if (!p.has_value() || p->x < mx || p->x > static_cast<float>(width) - mx || p->y < my ||
        p->y > static_cast<float>(height) - my) {
      return false;
    }
  }
  return true;
}

absl::StatusOr<Vec3> ParsePoint(absl::string_view flag, absl::string_view text) {
  const std::vector<absl::string_view> parts = absl::StrSplit(text, ',');
  if (parts.size() != 3) {
    return absl::InvalidArgumentError(
        absl::StrCat("--", flag, ": want x,y,z (three numbers, metres), got \"", text, "\""));
  }
  Vec3 point{};
  constexpr char kAxes[] = "xyz";
  for (size_t a = 0; a < 3; ++a) {
    double value = 0.0;
    if (!absl::SimpleAtod(absl::StripAsciiWhitespace(parts[a]), &value)) {
      return absl::InvalidArgumentError(absl::StrCat("--", flag, ": ", std::string(1, kAxes[a]),
                                                     " \"", parts[a], "\" is not a number"));
    }
    point[a] = static_cast<float>(value);
    if (!std::isfinite(point[a])) {
      return absl::InvalidArgumentError(absl::StrCat("--", flag, ": ", std::string(1, kAxes[a]),
                                                     " \"", parts[a], "\" is not finite"));
    }
  }
  return point;
}

}  // namespace

Camera DefaultCamera(const std::array<float, 3>& room_size_m, float aspect,
                     float vertical_fov_deg) {
  const Vec3 size = {std::max(room_size_m[0], 0.1f), std::max(room_size_m[1], 0.1f),
                     std::max(room_size_m[2], 0.1f)};
  const Vec3 target = {0.5f * size[0], 0.4f * size[1], 0.5f * size[2]};
  // Unit vector from the target towards the eye: 45 degrees up, halfway between -x and -z.
  const float up = std::sqrt(0.5f);
  const Vec3 toward_eye = {-0.5f, up, -0.5f};
  const float diagonal = std::sqrt(size[0] * size[0] + size[1] * size[1] + size[2] * size[2]);
  const int height = kFitHeight;
  const int width =
      std::clamp(static_cast<int>(std::lround(kFitHeight * aspect)), 1, kMaxImageSize);
  Camera camera{target, target, vertical_fov_deg};
  const auto place = [&](float distance_m) {
    for (size_t a = 0; a < 3; ++a) camera.eye_m[a] = target[a] + distance_m * toward_eye[a];
  };
  // The nearest distance that fits, by bisection: corners only leave the image as the eye nears.
  float lo = 0.01f * diagonal;
  float hi = 100.0f * diagonal;
  place(hi);
  if (!CornersFit(camera, size, width, height)) return camera;
  for (int i = 0; i < 48; ++i) {
    const float mid = 0.5f * (lo + hi);
    place(mid);
    (CornersFit(camera, size, width, height) ? hi : lo) = mid;
  }
  place(hi);
  return camera;
}

absl::StatusOr<CameraChoice> ParseCameraChoice(absl::string_view eye, absl::string_view target,
                                               std::optional<double> fov_deg) {
  CameraChoice choice;
  if (!eye.empty()) {
    absl::StatusOr<Vec3> point = ParsePoint("camera_eye", eye);
    if (!point.ok()) return point.status();
    choice.eye_m = *point;
  }
  if (!target.empty()) {
    absl::StatusOr<Vec3> point = ParsePoint("camera_target", target);
    if (!point.ok()) return point.status();
    choice.target_m = *point;
  }
  if (fov_deg.has_value()) {
    const double fov = *fov_deg;
    if (!std::isfinite(fov) || !(fov > 0.0 && fov < 180.0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--fov_deg: must be finite and in (0, 180) degrees, got ", fov));
    }
    choice.vertical_fov_deg = static_cast<float>(fov);
  }
  if (choice.eye_m.has_value() && choice.target_m.has_value()) {
    const Vec3& e = *choice.eye_m;
    const Vec3& t = *choice.target_m;
    const double dx = e[0] - t[0], dy = e[1] - t[1], dz = e[2] - t[2];
    if (!(std::sqrt(dx * dx + dy * dy + dz * dz) > 1e-6)) {
      return absl::InvalidArgumentError(absl::StrCat("--camera_eye and --camera_target: both are (",
                                                     e[0], ", ", e[1], ", ", e[2],
                                                     "); the camera needs a direction"));
    }
  }
  return choice;
}

Camera ResolveCamera(const CameraChoice& choice, const std::array<float, 3>& room_size_m,
                     float aspect) {
  Camera camera =
      DefaultCamera(room_size_m, aspect, choice.vertical_fov_deg.value_or(kDefaultFovDeg));
  if (choice.eye_m.has_value()) camera.eye_m = *choice.eye_m;
  if (choice.target_m.has_value()) camera.target_m = *choice.target_m;
  return camera;
}

}  // namespace smoke::render
