// rng/counter_rng.h in GLSL, bit for bit: a pure function of (seed, stream, counter) in
// 32-bit integer operations only. The 64-bit seed arrives as its low and high words.

uint Mix32(uint x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

uint CounterHash(uint seed_lo, uint seed_hi, uint a, uint b, uint draw) {
  uint h = Mix32(seed_lo ^ 0x9e3779b9u);
  h = Mix32(h ^ seed_hi);
  h = Mix32(h ^ a);
  h = Mix32(h + b * 0x85ebca6bu);
  return Mix32(h ^ (draw * 0xc2b2ae35u));
}

// The top 24 bits as a float in [0, 1).
float UnitFloat(uint bits) { return float(bits >> 8) * (1.0 / 16777216.0); }
