// LightThroughSmoke: clear air passes all the light, a layer shadows what lies under it by
// Beer-Lambert along the light's slanted path, and a column of smoke casts its shadow away from
// the light.
#include "client/render/smoke_lighting.h"

#include <cmath>
#include <vector>

#include "gtest/gtest.h"

namespace smoke::render {
namespace {

size_t At(const std::array<int, 3>& n, int i, int j, int k) {
  return static_cast<size_t>(i) +
         static_cast<size_t>(n[0]) *
             (static_cast<size_t>(j) + static_cast<size_t>(n[1]) * static_cast<size_t>(k));
}

TEST(SmokeLightingTest, ClearAirIsFullyLit) {
  const std::array<int, 3> n = {6, 5, 4};
  std::vector<float> light;
  LightThroughSmoke(std::vector<float>(6 * 5 * 4, 0.0f), n, 0.25f, {0.0f, 1.0f, 0.0f}, 2.0f,
                    &light);
  ASSERT_EQ(light.size(), 120u);
  for (float l : light) EXPECT_FLOAT_EQ(l, 1.0f);
}

TEST(SmokeLightingTest, AUniformLayerDimsTheLightByBeerLambertAlongTheSlantedPath) {
  // Straight down: the light at layer j has crossed (ny - 1 - j + 0.5) cells of density 1.
  const std::array<int, 3> n = {4, 8, 4};
  const float h = 0.25f;
  const float sigma = 2.0f;
  const double h_d = h;
  const double sigma_d = sigma;
  std::vector<float> light;
  LightThroughSmoke(std::vector<float>(4 * 8 * 4, 1.0f), n, h, {0.0f, 1.0f, 0.0f}, sigma, &light);
  for (int j = 0; j < 8; ++j) {
    const double path_m = (7 - j + 0.5) * h_d;
    EXPECT_NEAR(light[At(n, 1, j, 2)], std::exp(-sigma_d * path_m), 1e-5) << j;
  }
  // Slanted at 60 degrees from the vertical, the path is twice as long (sideways beyond the
  // grid is clear air, so look at a wide grid's middle, upstream of its edge).
  const std::array<int, 3> wide = {64, 4, 4};
  const float up = 0.5f;
  LightThroughSmoke(std::vector<float>(64 * 4 * 4, 1.0f), wide, h,
                    {std::sqrt(1.0f - up * up), up, 0.0f}, sigma, &light);
  EXPECT_NEAR(light[At(wide, 20, 0, 2)], std::exp(-sigma_d * 3.5 * h_d / 0.5), 1e-4);
}

TEST(SmokeLightingTest, AColumnShadowsTheCellsAwayFromTheLight) {
  // A dense column at i = 4 over the top half; light from +x above (towards the light: +x, +y).
  const std::array<int, 3> n = {12, 8, 1};
  std::vector<float> density(12 * 8, 0.0f);
  for (int j = 4; j < 8; ++j) density[At(n, 4, j, 0)] = 4.0f;
  std::vector<float> light;
  const float s = std::sqrt(0.5f);
  LightThroughSmoke(density, n, 0.25f, {s, s, 0.0f}, 2.0f, &light);
  // The shadow falls down and away from the light, one cell sideways per layer: the ray through
  // the column's foot (4, 4) reaches j = 1 at i = 1, dark; at i = 8 the ray misses the column.
  EXPECT_LT(light[At(n, 1, 1, 0)], 0.5f);
  EXPECT_GT(light[At(n, 8, 1, 0)], 0.99f);
  EXPECT_GT(light[At(n, 2, 1, 0)], 0.99f);  // beside the shadow
}

}  // namespace
}  // namespace smoke::render
