// The per-particle end of the update, shared by the CPU solvers so that they agree on where a
// particle goes once they agree on its velocity: heat decay and the collision-aware move.
//
// Move: the displacement d = a u dt is split into n = ceil(max_axis |d| / h) sub-steps, so no
// sub-step crosses more than one cell on any axis and a one-cell wall cannot be tunnelled. In
// each sub-step the axes move in the order x, y, z; a move into a solid cell is cancelled on
// that axis for the rest of the step (the particle slides along walls and ceilings); a move
// into an open cell makes the particle leave the room.
#ifndef SMOKE_SERVER_SIM_PARTICLE_MOTION_H_
#define SMOKE_SERVER_SIM_PARTICLE_MOTION_H_

#include <algorithm>
#include <cmath>

#include "rng/counter_rng.h"
#include "rng/turbulent_kick.h"
#include "server/sim/cell_map.h"
#include "server/sim/model_params.h"

namespace smoke::sim {

// Sub-steps are capped; validation (ModelParams::CheckStepLength) keeps every step within it.
inline constexpr int kMaxSubSteps = 16;
static_assert(kMaxSubSteps == static_cast<int>(ModelParams::kMaxStepCells));

// Heat decay factor over dt for a particle in a cell holding `count` particles.
inline float HeatDecay(float dt_over_tau, float thin_factor, float count, float inv_rho0) {
  const float thin = std::max(0.0f, 1.0f - count * inv_rho0);
  return std::exp(-dt_over_tau * (1.0f + thin_factor * thin));
}

// The ceiling jet's share for the particles of a cell holding `count` (CellMap::SetCeilingJets):
// the jet carries a volume flux, so in a cell packed beyond rho0 each particle moves less. A
// particle then moves by ((v dt) * flux) * heat along x and z, in that order of products on
// every backend.
inline float CeilingJetFlux(float count, float inv_rho0) {
  return 1.0f / std::max(1.0f, count * inv_rho0);
}

// Turbulent mixing: the random part of a particle's displacement in a step, added to d. Per
// axis uniform in [-amplitude, amplitude] (amplitude = sqrt(3) sigma for a diffusivity D:
// sigma = sqrt(2 D dt)), drawn from the counter hash of (seed, step, id) (rng/turbulent_kick.h),
// so every backend and every thread order draws the same kick, and the codec can predict it.
// `prefix` is rng::KickPrefix(seed, step): the same for every particle of the step, so callers
// compute it once per step.
inline void AddTurbulentKick(uint32_t prefix, uint32_t id, float amplitude_m, float d[3]) {
  for (uint32_t axis = 0; axis < 3; ++axis) {
    const float u = rng::UnitFloat(rng::CounterDraw(prefix, 3u * id + axis));
    d[axis] += amplitude_m * (2.0f * u - 1.0f);
  }
}

enum class MoveResult { kStayed, kExited };

// Moves (x, y, z) by (dx, dy, dz) metres against the cell map. Returns kExited when the particle
// entered an open cell (its position is then the last free one).
inline MoveResult MoveParticle(const CellMap& map, float& x, float& y, float& z, float dx,
                               float dy, float dz) {
  if (!(std::isfinite(dx) && std::isfinite(dy) && std::isfinite(dz))) return MoveResult::kStayed;
  const float longest = std::max({std::fabs(dx), std::fabs(dy), std::fabs(dz)});
  const int n = std::clamp(static_cast<int>(std::ceil(longest / map.cell_size_m())), 1,
                           kMaxSubSteps);
  const float inv_n = 1.0f / static_cast<float>(n);
  float step[3] = {dx * inv_n, dy * inv_n, dz * inv_n};
  float* pos[3] = {&x, &y, &z};
  const int extent[3] = {map.nx(), map.ny(), map.nz()};
  // The particle's cell, kept current; a move that stays in it needs no test (it is free).
  int cell[3] = {map.AxisCell(x, extent[0]), map.AxisCell(y, extent[1]),
                 map.AxisCell(z, extent[2])};
  for (int s = 0; s < n; ++s) {
    for (int axis = 0; axis < 3; ++axis) {
      if (step[axis] == 0.0f) continue;
      const float old = *pos[axis];
      *pos[axis] = old + step[axis];
      const int moved_to = map.AxisCell(*pos[axis], extent[axis]);
      if (moved_to == cell[axis]) continue;
      const int was = cell[axis];
      cell[axis] = moved_to;
      const CellType type = map.Type(map.Index(cell[0], cell[1], cell[2]));
      if (type == CellType::kSolid) {
        *pos[axis] = old;
        cell[axis] = was;
        step[axis] = 0.0f;
      } else if (type == CellType::kOpen) {
        *pos[axis] = old;
        return MoveResult::kExited;
      }
    }
  }
  return MoveResult::kStayed;
}

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_PARTICLE_MOTION_H_
