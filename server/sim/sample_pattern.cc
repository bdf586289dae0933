#include "server/sim/sample_pattern.h"

#include <algorithm>
#include <cmath>

namespace smoke::sim {
namespace {

SampleVector Make(int dx, int dy, int dz, int level) {
  const float len = std::sqrt(static_cast<float>(dx * dx + dy * dy + dz * dz));
  const float ny = static_cast<float>(dy) / len;
  const float weight = level == 2 ? kLevelTwoWeight : 1.0f;
  return {dx, dy, dz, level, std::max(0.0f, ny), std::max(0.0f, -ny), weight};
}

std::array<SampleVector, kSampleCount> BuildPattern() {
  std::array<SampleVector, kSampleCount> out{};
  int n = 0;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx != 0 || dy != 0 || dz != 0) out[n++] = Make(dx, dy, dz, 1);
      }
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      int d[3] = {0, 0, 0};
      d[axis] = 2 * sign;
      out[n++] = Make(d[0], d[1], d[2], 2);
    }
  }
  for (int sz : {-2, 2}) {
    for (int sy : {-2, 2}) {
      for (int sx : {-2, 2}) out[n++] = Make(sx, sy, sz, 2);
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      int d[3] = {0, 0, 0};
      d[axis] = 3 * sign;
      out[n++] = Make(d[0], d[1], d[2], 3);
    }
  }
  return out;
}

}  // namespace

int SampleCountForLevels(int levels) {
  switch (std::clamp(levels, 1, kMaxSampleLevels)) {
    case 1:
      return 26;
    case 2:
      return 40;
    default:
      return 46;
  }
}

const std::array<SampleVector, kSampleCount>& SamplePattern() {
  static const std::array<SampleVector, kSampleCount> pattern = BuildPattern();
  return pattern;
}

}  // namespace smoke::sim
