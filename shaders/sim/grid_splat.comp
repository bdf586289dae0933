#version 310 es
// Counts particles [first_particle, particle_count) into the density grid. Integer atomics, so
// the totals are the same whatever order the invocations run in.
#include "sim_bindings.h"
#include "sim_common.glsl"

layout(local_size_x = SMOKE_WORKGROUP_SIZE) in;
layout(std430, binding = SMOKE_SSBO_PARTICLES) readonly buffer ParticlesBlock { vec4 particles[]; };
layout(std430, binding = SMOKE_SSBO_GRID) buffer GridBlock { uint grid[]; };

void main() {
  uint i = GlobalIndex() + uint(u.first_particle);
  if (i >= uint(u.particle_count)) return;
  atomicAdd(grid[CellIndex(CellOf(particles[i].xyz))], 1u);
}
