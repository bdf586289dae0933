#include "client/render/smoke_lighting.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace smoke::render {
namespace {

struct LayerSample {
  float density = 0.0f;
  float light = 1.0f;
};

// Bilinear in layer `j` at fractional cell coordinates (x, z) (cell centres at whole numbers);
// samples beyond the layer's sides read clear air in full light.
LayerSample SampleLayer(const std::vector<float>& density, const std::vector<float>& light,
                        const std::array<int, 3>& size, int j, float x, float z) {
  const int i0 = static_cast<int>(std::floor(x));
  const int k0 = static_cast<int>(std::floor(z));
  const float fx = x - static_cast<float>(i0);
  const float fz = z - static_cast<float>(k0);
  LayerSample out{0.0f, 0.0f};
  for (int dk = 0; dk < 2; ++dk) {
    for (int di = 0; di < 2; ++di) {
      const float w = (di == 1 ? fx : 1.0f - fx) * (dk == 1 ? fz : 1.0f - fz);
      const int i = i0 + di;
      const int k = k0 + dk;
      if (i < 0 || k < 0 || i >= size[0] || k >= size[2]) {
        out.light += w;
        continue;
      }
      const size_t at =
          static_cast<size_t>(i) +
          static_cast<size_t>(size[0]) *
              (static_cast<size_t>(j) + static_cast<size_t>(size[1]) * static_cast<size_t>(k));
      out.density += w * density[at];
      out.light += w * light[at];
    }
  }
  return out;
}

}  // namespace

void LightThroughSmoke(const std::vector<float>& density, const std::array<int, 3>& size,
                       float cell_m, const std::array<float, 3>& light_toward,
                       float extinction_per_m, std::vector<float>* out) {
  out->assign(density.size(), 1.0f);
  if (size[0] < 1 || size[1] < 1 || size[2] < 1) return;
  const float up = std::max(light_toward[1], 0.1f);
  // Per layer climbed, the light's ray moves this many cells sideways and this far.
  const float dx = light_toward[0] / up;
  const float dz = light_toward[2] / up;
  const float sigma_ds = extinction_per_m * cell_m / up;
  const auto index = [&size](int i, int j, int k) {
    return static_cast<size_t>(i) +
           static_cast<size_t>(size[0]) *
               (static_cast<size_t>(j) + static_cast<size_t>(size[1]) * static_cast<size_t>(k));
  };
  for (int j = size[1] - 1; j >= 0; --j) {
    for (int k = 0; k < size[2]; ++k) {
      for (int i = 0; i < size[0]; ++i) {
        const size_t at = index(i, j, k);
        const float here = std::max(density[at], 0.0f);
        if (j == size[1] - 1) {  // half a layer from the grid's top to the centre
          (*out)[at] = std::exp(-0.5f * sigma_ds * here);
          continue;
        }
        const LayerSample above = SampleLayer(
            density, *out, size, j + 1, static_cast<float>(i) + dx, static_cast<float>(k) + dz);
        (*out)[at] =
            above.light * std::exp(-0.5f * sigma_ds * (std::max(above.density, 0.0f) + here));
      }
    }
  }
}

}  // namespace smoke::render
