#include "server/physics/vent_flow.h"

#include <algorithm>
#include <cmath>

#include "server/physics/plume.h"

namespace smoke::physics {
namespace {

double TotalOutflowKgPerS(const std::vector<VentOpening>& openings, double upper_over_ambient,
                          double interface_m) {
  double total = 0.0;
  for (const VentOpening& o : openings) total += VentOutflowKgPerS(o, upper_over_ambient, interface_m);
  return total;
}

}  // namespace

double NeutralPlaneM(const VentOpening& opening, double upper_over_ambient) {
  const double r = std::max(upper_over_ambient, 1.0);
  return opening.sill_m + (opening.head_m - opening.sill_m) / (1.0 + std::cbrt(r));
}

double VentOutflowKgPerS(const VentOpening& opening, double upper_over_ambient,
                         double interface_m) {
  const double r = upper_over_ambient;
  if (!(r > 1.0) || !(opening.width_m > 0.0) || !(opening.head_m > opening.sill_m)) return 0.0;
  const double n = NeutralPlaneM(opening, r);
  const double from = std::max(n, interface_m);
  if (!(from < opening.head_m)) return 0.0;
  const double rho_u = AirDensityKgPerM3(kAmbientTemperatureK) / r;
  const double speed_scale = kVentDischargeCoefficient * std::sqrt(2.0 * kGravityMPerS2 * (r - 1.0));
  const double span = std::pow(opening.head_m - n, 1.5) - std::pow(from - n, 1.5);
  return rho_u * opening.width_m * speed_scale * (2.0 / 3.0) * span;
}

double WallLossKwPerK(double area_m2) {
  return std::max(area_m2, 0.0) * kWallHeatTransferWPerM2K / 1000.0;
}

VentThroughput LayerVentThroughput(const std::vector<VentOpening>& openings, double convective_kw,
                                   double interface_m, double wall_loss_kw_per_k,
                                   double max_rise_k) {
  VentThroughput t;
  if (!(convective_kw > 0.0) || !(max_rise_k > 0.0) || openings.empty()) return t;
  const double loss = std::max(wall_loss_kw_per_k, 0.0);
  const double cp = kAirSpecificHeatKjPerKgK;
  // The layer's temperature ratio Tu / Ta at throughput m.
  const auto ratio = [&](double m) {
    return 1.0 + convective_kw / ((m * cp + loss) * kAmbientTemperatureK);
  };
  // The layer's excess outflow over its throughput, G(m) = m_out(r(m)) - m, from the hottest
  // delivered gas allowed (m_min) on; G falls to -m for large m.
  const double m_min = convective_kw / (cp * max_rise_k);
  const auto excess = [&](double m) { return TotalOutflowKgPerS(openings, ratio(m), interface_m) - m; };
  double m = 0.0;
  if (!(excess(m_min) > 0.0)) {
    m = TotalOutflowKgPerS(openings, ratio(m_min), interface_m);
    t.temperature_rise_k = max_rise_k;
    t.layer_rise_k = (ratio(m_min) - 1.0) * kAmbientTemperatureK;
  } else {
    double lo = m_min;
    double hi = 2.0 * m_min;
    while (excess(hi) > 0.0) hi *= 2.0;  // m_out is bounded, so this ends
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (excess(mid) > 0.0 ? lo : hi) = mid;
    }
    m = 0.5 * (lo + hi);
    t.temperature_rise_k = convective_kw / (m * cp);
    t.layer_rise_k = (ratio(m) - 1.0) * kAmbientTemperatureK;
  }
  t.mass_flow_kg_per_s = m;
  t.volume_flow_m3_per_s =
      m * (1.0 + t.temperature_rise_k / kAmbientTemperatureK) / AirDensityKgPerM3(kAmbientTemperatureK);
  return t;
}

}  // namespace smoke::physics
