#version 310 es
// Compaction, pass 3 of 3: every kept particle goes to its block's offset plus its prefix in the
// output buffers.
#include "sim_bindings.h"
#include "sim_common.glsl"

layout(local_size_x = SMOKE_WORKGROUP_SIZE) in;
layout(std430, binding = SMOKE_SSBO_PARTICLES) readonly buffer ParticlesBlock { vec4 particles[]; };
layout(std430, binding = SMOKE_SSBO_IDS) readonly buffer IdsBlock { uint ids[]; };
layout(std430, binding = SMOKE_SSBO_KEEP) readonly buffer KeepBlock { uint keep[]; };
layout(std430, binding = SMOKE_SSBO_PREFIX) readonly buffer PrefixBlock { uint prefix[]; };
layout(std430, binding = SMOKE_SSBO_BLOCK_SUMS) readonly buffer BlockSumsBlock { uint block_sums[]; };
layout(std430, binding = SMOKE_SSBO_PARTICLES_OUT) writeonly buffer ParticlesOutBlock { vec4 particles_out[]; };
layout(std430, binding = SMOKE_SSBO_IDS_OUT) writeonly buffer IdsOutBlock { uint ids_out[]; };

void main() {
  uint i = GlobalIndex();
  if (i >= uint(u.particle_count) || keep[i] == 0u) return;
  uint to = block_sums[GroupIndex()] + prefix[i];
  particles_out[to] = particles[i];
  ids_out[to] = ids[i];
}
