#include "server/sim/emission_plan.h"

#include "rng/counter_rng.h"

namespace smoke::sim {

BirthPosition PlaceBirth(const EmissionPlan::Burst& burst, uint64_t seed, uint64_t step,
                         uint32_t k, const CellMap& cells) {
  const float h = cells.cell_size_m();
  const uint32_t draw = 3 * k;
  const auto stream = static_cast<uint32_t>(step);
  const uint32_t b = burst.stream;
  float x = burst.x_m +
            burst.half_side_m * (2.0f * rng::UnitFloat(rng::CounterHash(seed, stream, b, draw)) - 1.0f);
  const float rise = 0.5f * h + burst.column_m;
  float y = burst.base_y_m + rise * rng::UnitFloat(rng::CounterHash(seed, stream, b, draw + 1));
  float z = burst.z_m + burst.half_side_m *
                            (2.0f * rng::UnitFloat(rng::CounterHash(seed, stream, b, draw + 2)) - 1.0f);
  if (cells.TypeAt(x, y, z) != CellType::kFree) {
    x = burst.x_m;
    y = burst.base_y_m + 0.25f * h;
    z = burst.z_m;
  }
  return {x, y, z};
}

void AppendBirths(const EmissionPlan& plan, const CellMap& cells, ParticleSet* out) {
  for (const EmissionPlan::Burst& burst : plan.bursts) {
    for (uint32_t k = 0; k < burst.count; ++k) {
      const BirthPosition p = PlaceBirth(burst, plan.seed, plan.step, k, cells);
      out->push_back(p.x_m, p.y_m, p.z_m, 1.0f, burst.first_id + k);
    }
  }
}

}  // namespace smoke::sim
