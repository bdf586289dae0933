// FireSpec: a scenario fire's physics, read from its smoke.v1.Fire: the design HRR curve and the
// fuel (convective fraction, soot yield, heat of combustion), with the documented defaults
// filled in. The one place that checks those fields: the scenario validator reports its errors
// and the simulation builds its fires from it, so the two can never disagree.
//
//   absl::StatusOr<std::optional<FireSpec>> spec = FireSpecFromProto(fire);
//   if (!spec.ok()) ...  // InvalidArgument, message starts with the field, e.g. "hrr.steady.hrr_kw"
//   if (!spec->has_value()) ...  // no hrr: a bare model source (emission_particles_per_s)
//
// Plain data and pure functions; thread-safe.
#ifndef SMOKE_SERVER_PHYSICS_FIRE_SPEC_H_
#define SMOKE_SERVER_PHYSICS_FIRE_SPEC_H_

#include <optional>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "server/physics/hrr_curve.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::physics {

// The largest heat release rate a curve may reach (kW): 1 GW, ten times the largest design fires
// (warehouse and tunnel fires reach about 100 MW); it keeps every derived rate finite.
inline constexpr double kMaxHrrKw = 1e6;

// InvalidArgument "<field>: must be in [0, 1e+06] kW, got v" unless 0 <= hrr_kw <= kMaxHrrKw.
absl::Status CheckHrrKw(absl::string_view field, double hrr_kw);

struct Fuel {
  double convective_fraction = kDefaultConvectiveFraction;
  double soot_yield_kg_per_kg = kDefaultSootYieldKgPerKg;
  double heat_of_combustion_kj_per_kg = kDefaultHeatOfCombustionKjPerKg;
};

struct FireSpec {
  HrrCurve curve;  // time 0 = ignition
  Fuel fuel;
  double extinguish_decay_s = 0.0;
};

// The curve of a proto HrrCurve. InvalidArgument naming the field (relative to the HrrCurve:
// "steady.hrr_kw", "table.points[2].t_s", "shape: ...") for a missing shape or a bad value.
absl::StatusOr<HrrCurve> HrrCurveFromProto(const smoke::v1::HrrCurve& proto);

// The physics of `fire`, or nullopt when it has no hrr (a bare model source; then the fuel
// fields must be unset). InvalidArgument naming the field relative to the Fire ("hrr.steady.
// hrr_kw", "soot_yield_kg_per_kg", ...) for a bad or contradictory value: an hrr together with
// a non-zero emission_particles_per_s, fuel fields without an hrr, out-of-range fuel values.
absl::StatusOr<std::optional<FireSpec>> FireSpecFromProto(const smoke::v1::Fire& fire);

}  // namespace smoke::physics

#endif  // SMOKE_SERVER_PHYSICS_FIRE_SPEC_H_
