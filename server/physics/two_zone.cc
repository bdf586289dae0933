#include "server/physics/two_zone.h"

#include <algorithm>
#include <cmath>

namespace smoke::physics {
namespace {

// Mean of the piecewise-constant profile over [lo, hi] (lo < hi, inside the profile).
double MeanOver(const std::vector<double>& t, double dz, double lo, double hi) {
  double sum = 0.0;
  for (size_t j = 0; j < t.size(); ++j) {
    const double a = std::max(lo, static_cast<double>(j) * dz);
    const double b = std::min(hi, static_cast<double>(j + 1) * dz);
    if (b > a) sum += t[j] * (b - a);
  }
  return sum / (hi - lo);
}

}  // namespace

TwoZone JanssensTranTwoZone(const std::vector<double>& temperature_k, double cell_size_m) {
  TwoZone out;
  if (temperature_k.empty()) return out;
  const double h = static_cast<double>(temperature_k.size()) * cell_size_m;
  double i1 = 0.0;
  double i2 = 0.0;
  for (const double t : temperature_k) {
    i1 += t * cell_size_m;
    i2 += cell_size_m / t;
  }
  const double tl = temperature_k.front();
  const double denominator = i1 + i2 * tl * tl - 2.0 * tl * h;
  double z = h;
  if (std::abs(denominator) > 1e-12 * i1) z = tl * (i1 * i2 - h * h) / denominator;
  if (!std::isfinite(z)) z = h;
  z = std::clamp(z, 0.0, h);
  const double upper = z < h ? MeanOver(temperature_k, cell_size_m, z, h) : temperature_k.back();
  if (upper - tl < 1.0) {
    out.interface_m = h;
    out.upper_k = MeanOver(temperature_k, cell_size_m, 0.0, h);
    out.lower_k = out.upper_k;
    return out;
  }
  out.interface_m = z;
  out.upper_k = upper;
  out.lower_k = z > 0.0 ? MeanOver(temperature_k, cell_size_m, 0.0, z) : tl;
  return out;
}

}  // namespace smoke::physics
