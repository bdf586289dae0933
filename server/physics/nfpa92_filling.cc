#include "server/physics/nfpa92_filling.h"

#include <algorithm>
#include <cmath>

namespace smoke::physics {
namespace {

constexpr double kLowestFraction = 0.2;  // z / H below which neither correlation applies
constexpr double kTgReferenceKw = 1055.0;

double Aspect(const FillingSpace& s) { return s.floor_area_m2 / (s.height_m * s.height_m); }

double Clamp(const FillingSpace& s, double fraction) {
  if (!std::isfinite(fraction)) fraction = 1.0;  // t = 0: no layer yet
  return std::clamp(fraction, kLowestFraction, 1.0) * s.height_m;
}

double GrowthTimeS(double alpha_kw_per_s2) { return std::sqrt(kTgReferenceKw / alpha_kw_per_s2); }

}  // namespace

double Nfpa92SteadyLayerHeightM(const FillingSpace& space, double hrr_kw, double t_s) {
  const double x = t_s * std::cbrt(hrr_kw) * std::pow(space.height_m, -4.0 / 3.0) / Aspect(space);
  return Clamp(space, 1.11 - 0.28 * std::log(x));
}

double Nfpa92SteadyValidUntilS(const FillingSpace& space, double hrr_kw) {
  const double x = std::exp((1.11 - kLowestFraction) / 0.28);
  return x * Aspect(space) * std::pow(space.height_m, 4.0 / 3.0) / std::cbrt(hrr_kw);
}

double Nfpa92TSquaredLayerHeightM(const FillingSpace& space, double alpha_kw_per_s2, double t_s) {
  const double x = t_s * std::pow(GrowthTimeS(alpha_kw_per_s2), -0.4) *
                   std::pow(space.height_m, -0.8) * std::pow(Aspect(space), -0.6);
  return Clamp(space, 0.91 * std::pow(x, -1.45));
}

double Nfpa92TSquaredValidUntilS(const FillingSpace& space, double alpha_kw_per_s2) {
  const double x = std::pow(kLowestFraction / 0.91, -1.0 / 1.45);
  return x * std::pow(GrowthTimeS(alpha_kw_per_s2), 0.4) * std::pow(space.height_m, 0.8) *
         std::pow(Aspect(space), 0.6);
}

}  // namespace smoke::physics
