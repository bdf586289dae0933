// EmissionPlan: what the fires emit in one step, without the particles themselves.
//
// The Emitter (emitter.h) decides how many particles each burning fire emits in a step and
// which ids they get; that decision is an EmissionPlan, a few words per fire. Where particle k
// of a burst lands is then a pure function, PlaceBirth, of the burst, the seed, the step and k:
// CounterHash(seed, step, fire, 3k + {0, 1, 2}) spread uniformly over the square burner, in the
// bottom half of the cell layer it stands on and the burst's column above it. Every solver realises a plan in its own Step: the
// CPU backends call PlaceBirth (or AppendBirths), the GPU backend evaluates the same arithmetic
// in shaders/sim/emit.comp, so no particle data crosses the bus for births and every backend
// starts from the same particles, bit for bit.
//
// Plain data; PlaceBirth and AppendBirths are pure and thread-safe.
#ifndef SMOKE_SERVER_SIM_EMISSION_PLAN_H_
#define SMOKE_SERVER_SIM_EMISSION_PLAN_H_

#include <cstdint>
#include <vector>

#include "server/sim/cell_map.h"
#include "server/sim/particle_set.h"

namespace smoke::sim {

inline constexpr uint32_t kPlumeStreamBit = 0x80000000u;

struct EmissionPlan {
  // The particles one fire emits in the step.
  struct Burst {
    uint32_t fire = 0;          // index of the fire in the scenario
    // The counter hash's stream for the births' positions: the fire's index, with
    // kPlumeStreamBit set for the second burst a fire may emit in one step (emitter.h).
    uint32_t stream = 0;
    float x_m = 0.0f;           // burner centre
    float z_m = 0.0f;
    float base_y_m = 0.0f;      // bottom of the cell layer the burner stands on
    float half_side_m = 0.0f;   // half the side of the square burner
    // Births spread uniformly over [base_y_m, base_y_m + h / 2 + column_m]: 0 keeps them on
    // the burner; a fire's plume column up to the smoke layer (emitter.h) otherwise.
    float column_m = 0.0f;
    uint32_t count = 0;         // particles emitted
    uint32_t first_id = 0;      // id of the first; the k-th gets first_id + k (mod 2^32)
  };
  uint64_t seed = 0;
  uint64_t step = 0;
  std::vector<Burst> bursts;  // in fire order, only fires that emit

  // Births over all bursts.
  int64_t total() const {
    int64_t n = 0;
    for (const Burst& b : bursts) n += b.count;
    return n;
  }
};

struct BirthPosition {
  float x_m, y_m, z_m;
};

// Where particle k of `burst` is born. A draw that lands outside a free cell (a burner that
// overhangs a wall or an obstacle) is replaced by the burner's centre at a quarter cell above
// its base. `cells` gives the cell size and the types.
BirthPosition PlaceBirth(const EmissionPlan::Burst& burst, uint64_t seed, uint64_t step,
                         uint32_t k, const CellMap& cells);

// Appends the births of `plan` to `out` (heat 1), burst by burst, k ascending.
void AppendBirths(const EmissionPlan& plan, const CellMap& cells, ParticleSet* out);

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_EMISSION_PLAN_H_
