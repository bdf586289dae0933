// CurveRecipe: how an HrrCurve was built, kept beside it so that a saved room can build the same
// curve again. HrrCurve (physics/hrr_curve.h) is immutable and made only by its factories and
// by Extinguish / Reignite, so the base curve plus the events applied in order gives it back
// exactly: BuildCurve(recipe) == the curve, for every t.
//
// Plain value type and a pure function; thread-safe.
#ifndef SMOKE_SERVER_SIM_CURVE_RECIPE_H_
#define SMOKE_SERVER_SIM_CURVE_RECIPE_H_

#include <vector>

#include "absl/status/statusor.h"
#include "server/physics/hrr_curve.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::sim {

// One extinguish (decay_s used) or re-ignite event of an HRR curve, in the curve's own time.
struct CurveEvent {
  bool extinguish = false;
  double t_s = 0.0;
  double decay_s = 0.0;
};

struct CurveRecipe {
  smoke::v1::HrrCurve base;
  std::vector<CurveEvent> events;
};

// physics::HrrCurveFromProto(recipe.base), then each event in order. InvalidArgument naming
// the part ("base.steady.hrr_kw", "events[2]: ...") for a recipe that does not build.
absl::StatusOr<physics::HrrCurve> BuildCurve(const CurveRecipe& recipe);

// The recipe of physics::HrrCurve::Steady(hrr_kw) (no ramp).
CurveRecipe SteadyRecipe(double hrr_kw);

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_CURVE_RECIPE_H_
