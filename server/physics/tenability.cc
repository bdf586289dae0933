#include "server/physics/tenability.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace smoke::physics {

double VisibilityFactor(SignKind sign) {
  switch (sign) {
    case SignKind::kLightReflecting:
      return 3.0;
    case SignKind::kLightEmitting:
      return 8.0;
  }
  return std::numeric_limits<double>::quiet_NaN();  // not a SignKind value
}

double ExtinctionCoefficientPerM(double soot_kg_per_m3, double mass_extinction_m2_per_kg) {
  if (soot_kg_per_m3 <= 0.0) return 0.0;
  return mass_extinction_m2_per_kg * soot_kg_per_m3;
}

double VisibilityM(double soot_kg_per_m3, SignKind sign, double mass_extinction_m2_per_kg) {
  const double k_per_m = ExtinctionCoefficientPerM(soot_kg_per_m3, mass_extinction_m2_per_kg);
  if (std::isnan(k_per_m)) return k_per_m;
  if (k_per_m <= 0.0) return kMaxVisibilityM;
  return std::min(VisibilityFactor(sign) / k_per_m, kMaxVisibilityM);
}

double OpticalDensityPerM(double soot_kg_per_m3, double mass_extinction_m2_per_kg) {
  return ExtinctionCoefficientPerM(soot_kg_per_m3, mass_extinction_m2_per_kg) / std::numbers::ln10;
}

double ObscurationPercentPerM(double soot_kg_per_m3, double mass_extinction_m2_per_kg) {
  return 100.0 *
         -std::expm1(-ExtinctionCoefficientPerM(soot_kg_per_m3, mass_extinction_m2_per_kg));
}

bool SmokeDetectorActivated(double soot_kg_per_m3, double threshold_percent_per_m,
                            double mass_extinction_m2_per_kg) {
  return ObscurationPercentPerM(soot_kg_per_m3, mass_extinction_m2_per_kg) >=
         threshold_percent_per_m;
}

}  // namespace smoke::physics
