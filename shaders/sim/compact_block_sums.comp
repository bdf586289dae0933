#version 310 es
// Compaction, pass 2 of 3: one workgroup turns BLOCK_SUMS into their exclusive prefix, chunk by
// chunk with a running carry, and stores the total as Counters.alive.
#include "sim_bindings.h"
#include "sim_common.glsl"

layout(local_size_x = SMOKE_WORKGROUP_SIZE) in;
layout(std430, binding = SMOKE_SSBO_BLOCK_SUMS) buffer BlockSumsBlock { uint block_sums[]; };
layout(std430, binding = SMOKE_SSBO_COUNTERS) buffer CountersBlock { Counters counters; };

shared uint scan[SMOKE_WORKGROUP_SIZE];

void main() {
  uint lane = gl_LocalInvocationID.x;
  uint carry = 0u;
  uint blocks = uint(u.block_count);
  for (uint base = 0u; base < blocks; base += uint(SMOKE_WORKGROUP_SIZE)) {
    uint i = base + lane;
    uint value = i < blocks ? block_sums[i] : 0u;
    scan[lane] = value;
    barrier();
    for (uint offset = 1u; offset < uint(SMOKE_WORKGROUP_SIZE); offset <<= 1) {
      uint add = lane >= offset ? scan[lane - offset] : 0u;
      barrier();
      scan[lane] += add;
      barrier();
    }
    if (i < blocks) block_sums[i] = carry + scan[lane] - value;
    carry += scan[SMOKE_WORKGROUP_SIZE - 1];
    barrier();
  }
  if (lane == 0u) counters.alive = carry;
}
