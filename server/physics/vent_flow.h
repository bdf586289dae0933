// Vent flow of a hot smoke layer out through the openings in a room's side walls, and the
// throughput it sets for the layer (Emmons, SFPE Handbook "Vent flows"; the two-zone models'
// door flow).
//
// Above an opening's neutral plane N the layer, at Tu = r Ta, is pushed out at the orifice speed
// of its own density, v(y) = Cd sqrt(2 g (y - N) (rho_a - rho_u) / rho_u) = Cd sqrt(2 g (y - N)
// (r - 1)); only smoke can leave, so the outflow starts at a = max(N, interface):
//   m_out = rho_u Cd W sqrt(2 g (r - 1)) (2/3) ((head - N)^(3/2) - (a - N)^(3/2)).
// N is the well-mixed room's equal-mass plane, (head - N) / (N - sill) = r^(1/3).
//
// A layer that vents this way passes m_out whatever feeds it: when the plume delivers less, the
// rest is air from below the interface, mixed in where the inflow jet and the wall flows shear
// the layer (the lower layer's smoke in FDS's door room is that circulation). VentThroughput
// solves for the steady throughput m of a layer heated by Qc that loses heat to its bounding
// surface (ceiling and walls above the interface, area A) at hw = kWallHeatTransferWPerM2K:
// m = m_out(r) with the layer's rise r - 1 = Qc / ((m cp + hw A) Ta) (the steady energy balance
// Qc = m cp dT + hw A dT). For FDS's reference door (0.875 m x 2 m, 70 kW convective, a 4 x 3 x
// 4 m room, interface 0.6 m, A = 54 m^2) 0.78 kg/s at a 54 K layer rise, where FDS passes 0.77
// kg/s at 55 K; with adiabatic walls (A = 0) 0.93 kg/s at 75 K.
//
//   VentOpening door{.sill_m = 0.0, .head_m = 2.0, .width_m = 0.875};
//   VentThroughput t = LayerVentThroughput({door}, 70.0, /*interface_m=*/0.6,
//                                          WallLossKwPerK(54.0));
//
// Pure; thread-safe.
#ifndef SMOKE_SERVER_PHYSICS_VENT_FLOW_H_
#define SMOKE_SERVER_PHYSICS_VENT_FLOW_H_

#include <vector>

namespace smoke::physics {

inline constexpr double kVentDischargeCoefficient = 0.7;

// Heat transfer from a smoke layer to cold walls, convective plus radiative (natural convection
// gives 5-10 W/(m^2 K), a sooty layer's radiation to walls at ambient a few more), W/(m^2 K).
inline constexpr double kWallHeatTransferWPerM2K = 10.0;

// hw A of a layer bounded by `area_m2` of cold wall, kW/K.
double WallLossKwPerK(double area_m2);

// A side-wall opening, heights above the floor, metres.
struct VentOpening {
  double sill_m = 0.0;
  double head_m = 0.0;
  double width_m = 0.0;
};

// The equal-mass neutral plane of `opening` for a well-mixed layer at Tu / Ta =
// `upper_over_ambient` (>= 1).
double NeutralPlaneM(const VentOpening& opening, double upper_over_ambient);

// m_out above (kg/s) for a layer at Tu / Ta = `upper_over_ambient` whose interface is at
// `interface_m`; 0 for r <= 1, a degenerate opening, or an interface at or above the head.
double VentOutflowKgPerS(const VentOpening& opening, double upper_over_ambient,
                         double interface_m);

struct VentThroughput {
  double mass_flow_kg_per_s = 0.0;
  // Of the gas the fires deliver into the layer, Qc / (m cp): before the walls take their share.
  double temperature_rise_k = 0.0;
  double volume_flow_m3_per_s = 0.0;  // at that temperature
  double layer_rise_k = 0.0;          // of the layer itself, Qc / (m cp + hw A)
};

// The steady throughput of a layer heated by `convective_kw` that loses `wall_loss_kw_per_k`
// (hw A; 0: adiabatic) to its walls, venting through `openings` with its interface at
// `interface_m`. The delivered rise is capped at `max_rise_k` (smoke hotter than that is
// flame), and when the openings cannot pass even that hottest layer's mass (a leak, or an
// interface above the openings), the result is what they pass at the cap (possibly 0).
VentThroughput LayerVentThroughput(const std::vector<VentOpening>& openings, double convective_kw,
                                   double interface_m, double wall_loss_kw_per_k = 0.0,
                                   double max_rise_k = 500.0);

}  // namespace smoke::physics

#endif  // SMOKE_SERVER_PHYSICS_VENT_FLOW_H_
