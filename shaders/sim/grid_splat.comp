#version 310 es
// Counts particles [first_particle, particle_count) into the density grid. Integer atomics, so
// the totals are the same whatever order the invocations run in. With SMOKE_RELATIVE_HEAT the
// grid's second part, from padded_cells on, sums each cell's heat in ModelTables::HeatUnits, and
// the third, from 2 padded_cells on, each cell layer's in RowHeatUnits and its particles.
#include "sim_bindings.h"
#include "sim_common.glsl"

#ifndef SMOKE_RELATIVE_HEAT
#define SMOKE_RELATIVE_HEAT 0
#endif

layout(local_size_x = SMOKE_WORKGROUP_SIZE) in;
layout(std430, binding = SMOKE_SSBO_PARTICLES) readonly buffer ParticlesBlock { vec4 particles[]; };
layout(std430, binding = SMOKE_SSBO_GRID) buffer GridBlock { uint grid[]; };

void main() {
  uint i = GlobalIndex() + uint(u.first_particle);
  if (i >= uint(u.particle_count)) return;
  int cell = CellIndex(CellOf(particles[i].xyz));
  atomicAdd(grid[cell], 1u);
#if SMOKE_RELATIVE_HEAT
  uint units = uint(clamp(particles[i].w, 0.0, 1.0) * 65536.0);
  atomicAdd(grid[u.padded_cells + cell], units);
  int layer = 2 * u.padded_cells + (cell / u.stride_y) % u.padded_y;
  atomicAdd(grid[layer], units >> 8u);
  atomicAdd(grid[layer + u.padded_y], 1u);
#endif
}
