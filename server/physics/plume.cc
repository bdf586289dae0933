#include "server/physics/plume.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace smoke::physics {

double AirDensityKgPerM3(double temperature_k, double pressure_pa) {
  return pressure_pa * kAirMolarMassKgPerMol / (kGasConstantJPerMolK * temperature_k);
}

double MeanFlameHeightM(double qc_kw) {
  if (!(qc_kw > 0.0)) return std::isnan(qc_kw) ? qc_kw : 0.0;
  return 0.166 * std::pow(qc_kw, 0.4);
}

double PlumeMassFlowKgPerS(double qc_kw, double z_m) {
  if (std::isnan(qc_kw) || std::isnan(z_m)) return std::numeric_limits<double>::quiet_NaN();
  if (qc_kw <= 0.0 || z_m <= 0.0) return 0.0;
  if (z_m <= MeanFlameHeightM(qc_kw)) return 0.032 * std::pow(qc_kw, 0.6) * z_m;
  return 0.071 * std::cbrt(qc_kw) * std::pow(z_m, 5.0 / 3.0) + 0.0018 * qc_kw;
}

double PlumeCentrelineVelocityMPerS(double qc_kw, double z_m) {
  if (!(qc_kw > 0.0) || !(z_m > 0.0)) return std::isnan(qc_kw + z_m) ? qc_kw + z_m : 0.0;
  const double rho_cp_t = AirDensityKgPerM3(kAmbientTemperatureK) * kAirSpecificHeatKjPerKgK *
                          kAmbientTemperatureK;  // kJ/m^3, so Qc in kW gives m^3/s^3 below
  return 3.4 * std::cbrt(kGravityMPerS2 / rho_cp_t) * std::cbrt(qc_kw) / std::cbrt(z_m);
}

double CeilingJetVelocityMPerS(double q_kw, double ceiling_height_m, double r_m) {
  if (!(q_kw > 0.0) || !(ceiling_height_m > 0.0) || !(r_m >= 0.0)) return 0.0;
  const double turning_m = 0.15 * ceiling_height_m;
  if (r_m <= turning_m) return 0.96 * std::cbrt(q_kw / ceiling_height_m) * r_m / turning_m;
  return 0.195 * std::cbrt(q_kw) * std::sqrt(ceiling_height_m) / std::pow(r_m, 5.0 / 6.0);
}

double SmokeVolumeFlowM3PerS(double mass_flow_kg_per_s, double temperature_k,
                             double pressure_pa) {
  return mass_flow_kg_per_s / AirDensityKgPerM3(temperature_k, pressure_pa);
}

double PlumeTemperatureRiseK(double qc_kw, double mass_flow_kg_per_s, double cp_kj_per_kg_k) {
  if (!(qc_kw > 0.0)) return std::isnan(qc_kw) ? qc_kw : 0.0;
  if (!(mass_flow_kg_per_s > 0.0)) {
    return std::isnan(mass_flow_kg_per_s) ? mass_flow_kg_per_s
                                          : std::numeric_limits<double>::infinity();
  }
  return qc_kw / (mass_flow_kg_per_s * cp_kj_per_kg_k);
}

double HeskestadVirtualOriginM(double hrr_kw, double diameter_m) {
  return 0.083 * std::pow(std::max(hrr_kw, 0.0), 0.4) - 1.02 * diameter_m;
}

}  // namespace smoke::physics
