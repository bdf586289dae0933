// Smoke production of a fire: how much smoke-laden gas its plume delivers into the smoke layer,
// how hot, and how much soot, from the HRR and the height of the layer interface above the
// fuel. This is what ties the particle model to fire physics: a particle stands for h^3 / rho0
// of smoky gas, so a fire emits volume_flow_m3_per_s * rho0 / h^3 particles per second.
//
//   SmokeProduction p = PlumeSmokeProduction(100.0, Fuel{}, /*interface_height_m=*/2.0);
//   // p.mass_flow_kg_per_s = 1.05 (NFPA 92 at z = 2 m), p.soot_kg_per_s = 1.09e-4, ...
//
// The plume entrains ambient air below the interface only (above it, it stirs the layer's own
// gas, which adds no volume), so the mass it adds to the layer is NFPA 92's m(z) at the
// interface (plume.h). Its temperature is the plume's adiabatic mixing temperature,
// T_a + Qc / (m cp), and its volume m / rho(T) = m / rho_a + Qc / (rho_a cp T_a): the entrained
// air plus its thermal expansion. As the interface comes down to the fuel the entrainment goes
// to zero but the expansion term stays, so a smoke-logged room keeps pushing out
// Qc / (rho_a cp T_a) (0.2 m^3/s at 70 kW convective) through its leaks, as a real one does.
// The temperature is capped at kMaxSmokeTemperatureRiseK, the centreline excess at the flame
// tip (McCaffrey's intermittent region), since below that there is flame, not smoke.
//
// Pure; thread-safe.
#ifndef SMOKE_SERVER_PHYSICS_SMOKE_SOURCE_H_
#define SMOKE_SERVER_PHYSICS_SMOKE_SOURCE_H_

#include "server/physics/fire_spec.h"

namespace smoke::physics {

inline constexpr double kMaxSmokeTemperatureRiseK = 500.0;

struct SmokeProduction {
  double hrr_kw = 0.0;
  double convective_kw = 0.0;
  double mass_flow_kg_per_s = 0.0;  // ambient air entrained below the interface
  double temperature_rise_k = 0.0;  // of the delivered smoke above ambient, capped
  double volume_flow_m3_per_s = 0.0;  // delivered smoke, at its temperature
  double soot_kg_per_s = 0.0;
};

// `interface_height_m` is measured from the fuel surface (<= 0: the fire burns inside the
// layer). hrr_kw <= 0 gives all zeros. Inputs are expected finite (FireSpec is validated).
SmokeProduction PlumeSmokeProduction(double hrr_kw, const Fuel& fuel, double interface_height_m);

}  // namespace smoke::physics

#endif  // SMOKE_SERVER_PHYSICS_SMOKE_SOURCE_H_
