#include "server/report/color_map.h"

#include <array>
#include <cmath>

namespace smoke::report {
namespace {

// matplotlib's _viridis_data at entries round(i * 255 / 32), i = 0..32, times 255.
constexpr std::array<image::Rgb, 33> kViridis = {{
    {68, 1, 84},    {71, 13, 96},   {72, 24, 106},  {72, 35, 116},  {71, 45, 123},
    {69, 55, 129},  {66, 64, 134},  {62, 73, 137},  {59, 82, 139},  {55, 91, 141},
    {51, 99, 141},  {47, 107, 142}, {44, 114, 142}, {41, 122, 142}, {38, 130, 142},
    {35, 137, 142}, {33, 145, 140}, {31, 151, 139}, {31, 159, 136}, {33, 166, 133},
    {39, 173, 129}, {49, 181, 123}, {61, 188, 116}, {76, 194, 108}, {92, 200, 99},
    {110, 206, 88}, {129, 211, 77}, {149, 216, 64}, {170, 220, 50}, {192, 223, 37},
    {213, 226, 26}, {234, 229, 26}, {253, 231, 37},
}};

uint8_t Lerp(uint8_t a, uint8_t b, double f) {
  return static_cast<uint8_t>(std::lround(a + (b - a) * f));
}

}  // namespace

image::Rgb Viridis(double t) {
  if (!(t > 0.0)) return kViridis.front();  // also NaN
  if (t >= 1.0) return kViridis.back();
  const double x = t * static_cast<double>(kViridis.size() - 1);
  const auto i = static_cast<size_t>(x);
  const double f = x - static_cast<double>(i);
  const image::Rgb& a = kViridis[i];
  const image::Rgb& b = kViridis[i + 1];
  return {Lerp(a.r, b.r, f), Lerp(a.g, b.g, f), Lerp(a.b, b.b, f)};
}

}  // namespace smoke::report
