#version 310 es
// CounterHash(seed, a, b, draw) for draw in [0, particle_count): checks the GLSL port of
// rng/counter_rng.h against the C++ one, bit for bit.
#include "sim_bindings.h"
#include "sim_common.glsl"
#include "counter_rng.glsl"

layout(local_size_x = SMOKE_WORKGROUP_SIZE) in;
layout(std430, binding = SMOKE_SSBO_OUTPUT) writeonly buffer OutputBlock { uint result[]; };

void main() {
  uint i = GlobalIndex();
  if (i >= uint(u.particle_count)) return;
  result[i] = CounterHash(u.rng_seed_lo, u.rng_seed_hi, u.rng_a, u.rng_b, i);
}
