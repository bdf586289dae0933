// Counter-based random numbers: a pure function of (seed, stream, counter), so any backend, any
// thread and any order of evaluation draws the same numbers. Only 32-bit integer operations, so
// a GLSL shader (shaders/sim/counter_rng.glsl) reproduces them bit for bit. Shared by the
// simulation (births, turbulent kick) and the codec, whose particle deltas predict the kick.
#ifndef SMOKE_RNG_COUNTER_RNG_H_
#define SMOKE_RNG_COUNTER_RNG_H_

#include <cstdint>

namespace smoke::rng {

// A well-mixed 32-bit hash (lowbias32 by Chris Wellons).
constexpr uint32_t Mix32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

// The state of stream (seed, a, b) before its draws: computed once, it serves every draw.
constexpr uint32_t CounterPrefix(uint64_t seed, uint32_t a, uint32_t b) {
  uint32_t h = Mix32(static_cast<uint32_t>(seed) ^ 0x9e3779b9u);
  h = Mix32(h ^ static_cast<uint32_t>(seed >> 32));
  h = Mix32(h ^ a);
  return Mix32(h + b * 0x85ebca6bu);
}

// The `draw`-th 32-bit number of the stream whose prefix is `prefix`.
constexpr uint32_t CounterDraw(uint32_t prefix, uint32_t draw) {
  return Mix32(prefix ^ (draw * 0xc2b2ae35u));
}

// The `draw`-th 32-bit number of stream (seed, a, b).
constexpr uint32_t CounterHash(uint64_t seed, uint32_t a, uint32_t b, uint32_t draw) {
  return CounterDraw(CounterPrefix(seed, a, b), draw);
}

// Maps the top 24 bits to a float in [0, 1).
constexpr float UnitFloat(uint32_t bits) {
  return static_cast<float>(bits >> 8) * (1.0f / 16777216.0f);
}

}  // namespace smoke::rng

#endif  // SMOKE_RNG_COUNTER_RNG_H_
