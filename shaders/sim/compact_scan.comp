#version 310 es
// Compaction, pass 1 of 3: the exclusive prefix sum of KEEP within each block of
// SMOKE_WORKGROUP_SIZE particles (PREFIX), and each block's total (BLOCK_SUMS). Together with
// passes 2 and 3 this keeps the surviving particles in their order, so the result is the same
// on every run.
#include "sim_bindings.h"
#include "sim_common.glsl"

layout(local_size_x = SMOKE_WORKGROUP_SIZE) in;
layout(std430, binding = SMOKE_SSBO_KEEP) readonly buffer KeepBlock { uint keep[]; };
layout(std430, binding = SMOKE_SSBO_PREFIX) writeonly buffer PrefixBlock { uint prefix[]; };
layout(std430, binding = SMOKE_SSBO_BLOCK_SUMS) writeonly buffer BlockSumsBlock { uint block_sums[]; };

shared uint scan[SMOKE_WORKGROUP_SIZE];

void main() {
  uint i = GlobalIndex();
  uint lane = gl_LocalInvocationID.x;
  uint flag = i < uint(u.particle_count) ? keep[i] : 0u;
  scan[lane] = flag;
  barrier();
  // Hillis-Steele inclusive scan in shared memory.
  for (uint offset = 1u; offset < uint(SMOKE_WORKGROUP_SIZE); offset <<= 1) {
    uint add = lane >= offset ? scan[lane - offset] : 0u;
    barrier();
    scan[lane] += add;
    barrier();
  }
  if (i < uint(u.particle_count)) prefix[i] = scan[lane] - flag;
  if (lane == uint(SMOKE_WORKGROUP_SIZE - 1)) block_sums[GroupIndex()] = scan[lane];
}
