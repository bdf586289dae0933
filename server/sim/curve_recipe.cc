#include "server/sim/curve_recipe.h"

#include "absl/strings/str_cat.h"
#include "server/physics/fire_spec.h"

namespace smoke::sim {

absl::StatusOr<physics::HrrCurve> BuildCurve(const CurveRecipe& recipe) {
  absl::StatusOr<physics::HrrCurve> curve = physics::HrrCurveFromProto(recipe.base);
  if (!curve.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("base.", curve.status().message()));
  }
  for (size_t e = 0; e < recipe.events.size(); ++e) {
    const CurveEvent& event = recipe.events[e];
    curve = event.extinguish ? curve->Extinguish(event.t_s, event.decay_s)
                             : curve->Reignite(event.t_s);
    if (!curve.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("events[", e, "]: ", curve.status().message()));
    }
  }
  return curve;
}

CurveRecipe SteadyRecipe(double hrr_kw) {
  CurveRecipe recipe;
  recipe.base.mutable_steady()->set_hrr_kw(hrr_kw);
  return recipe;
}

}  // namespace smoke::sim
