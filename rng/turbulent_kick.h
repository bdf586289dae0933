// The turbulent kick, the random part of a particle's move (server/sim/particle_motion.h), as
// integers that anyone who knows the room's seed can reproduce: the simulation adds it to every
// particle each step, and the particle codec predicts it (a delta frame codes each particle's
// move since its keyframe less the kicks it took since then).
//
// In move `step` (the solver's move counter) particle `id` is kicked on axis a by
//   amplitude_m * KickUnits(KickPrefix(seed, step), id, a) / kKickUnitsPerAmplitude,
// exactly the float amplitude_m * (2 u - 1) with u = UnitFloat(CounterHash(seed, step,
// kKickStream, 3 id + a)): 2 u - 1 is a 25-bit fraction, so the integer form loses nothing, and
// sums of kicks over many steps stay exact in int64.
#ifndef SMOKE_RNG_TURBULENT_KICK_H_
#define SMOKE_RNG_TURBULENT_KICK_H_

#include <cstdint>

#include "rng/counter_rng.h"

namespace smoke::rng {

// Stream b of the kick: apart from the emitter's draws, whose b is a fire index.
inline constexpr uint32_t kKickStream = 0xFFFFFFFFu;
// KickUnits spans [-kKickUnitsPerAmplitude, kKickUnitsPerAmplitude).
inline constexpr int32_t kKickUnitsPerAmplitude = int32_t{1} << 24;

// The prefix of move `step`'s kick stream (the step's low 32 bits, as the solvers draw it).
constexpr uint32_t KickPrefix(uint64_t seed, uint64_t step) {
  return CounterPrefix(seed, static_cast<uint32_t>(step), kKickStream);
}

// The kick of particle `id` on axis `axis` (0..2) in units of amplitude / 2^24.
constexpr int32_t KickUnits(uint32_t prefix, uint32_t id, uint32_t axis) {
  return 2 * static_cast<int32_t>(CounterDraw(prefix, 3u * id + axis) >> 8) - kKickUnitsPerAmplitude;
}

}  // namespace smoke::rng

#endif  // SMOKE_RNG_TURBULENT_KICK_H_
