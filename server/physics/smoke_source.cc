#include "server/physics/smoke_source.h"

#include <algorithm>

#include "server/physics/plume.h"

namespace smoke::physics {

SmokeProduction PlumeSmokeProduction(double hrr_kw, const Fuel& fuel, double interface_height_m) {
  SmokeProduction p;
  if (!(hrr_kw > 0.0)) return p;
  p.hrr_kw = hrr_kw;
  p.convective_kw = ConvectiveHrrKw(hrr_kw, fuel.convective_fraction);
  p.mass_flow_kg_per_s = PlumeMassFlowKgPerS(p.convective_kw, interface_height_m);
  const double rho_a = AirDensityKgPerM3(kAmbientTemperatureK);
  // Entrained air at ambient density plus its expansion on heating by Qc (ideal gas): exact for
  // any m, and finite as m -> 0.
  p.volume_flow_m3_per_s = p.mass_flow_kg_per_s / rho_a +
                           p.convective_kw / (rho_a * kAirSpecificHeatKjPerKgK * kAmbientTemperatureK);
  p.temperature_rise_k =
      p.mass_flow_kg_per_s > 0.0
          ? std::min(PlumeTemperatureRiseK(p.convective_kw, p.mass_flow_kg_per_s),
                     kMaxSmokeTemperatureRiseK)
          : kMaxSmokeTemperatureRiseK;
  p.soot_kg_per_s =
      SootMassRateKgPerS(hrr_kw, fuel.soot_yield_kg_per_kg, fuel.heat_of_combustion_kj_per_kg);
  return p;
}

}  // namespace smoke::physics
