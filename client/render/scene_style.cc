#include "client/render/scene_style.h"

#include <algorithm>
#include <cmath>

namespace smoke::render {

const std::array<float, 3>& LightToward() {
  static const std::array<float, 3> light = [] {
    const float x = -0.35f, y = 1.0f, z = -0.55f;
    const float n = std::sqrt(x * x + y * y + z * z);
    return std::array<float, 3>{x / n, y / n, z / n};
  }();
  return light;
}

Rgb3 MaterialAlbedo(CellKind kind) {
  switch (kind) {
    case CellKind::kWall:
      return {0.88f, 0.87f, 0.85f};
    case CellKind::kObstacle:
      return {0.66f, 0.55f, 0.44f};
    case CellKind::kFloor:
      return {0.78f, 0.74f, 0.67f};
    case CellKind::kCeiling:
      return {0.92f, 0.92f, 0.92f};
    case CellKind::kDoor:
      return {0.40f, 0.55f, 0.74f};
    case CellKind::kWindow:
      return {0.60f, 0.78f, 0.90f};
    case CellKind::kVent:
      return {0.55f, 0.62f, 0.55f};
    case CellKind::kAir:
    case CellKind::kOutside:
      break;
  }
  return {0.0f, 0.0f, 0.0f};
}

Rgb3 ShadedColor(CellKind kind, Face face) {
  const int f = static_cast<int>(face);
  std::array<float, 3> normal{};
  normal[static_cast<size_t>(f / 2)] = f % 2 == 1 ? 1.0f : -1.0f;
  const std::array<float, 3>& l = LightToward();
  const float lit = std::max(0.0f, normal[0] * l[0] + normal[1] * l[1] + normal[2] * l[2]);
  const float shade = kAmbient + (1.0f - kAmbient) * lit;
  Rgb3 rgb = MaterialAlbedo(kind);
  for (float& c : rgb) c *= shade;
  return rgb;
}

}  // namespace smoke::render
