#version 310 es
// Resets the density grid to what the cells read when empty: 0, or SMOKE_SOLID_COUNT in a solid
// cell, and with SMOKE_RELATIVE_HEAT each cell's heat units and each cell layer's heat and count
// to 0 (its free cells stay). One invocation per padded cell.
#include "sim_bindings.h"
#include "sim_common.glsl"

#ifndef SMOKE_RELATIVE_HEAT
#define SMOKE_RELATIVE_HEAT 0
#endif

layout(local_size_x = SMOKE_WORKGROUP_SIZE) in;
layout(std430, binding = SMOKE_SSBO_GRID) writeonly buffer GridBlock { uint grid[]; };
layout(std430, binding = SMOKE_SSBO_CELL_TYPES) readonly buffer TypesBlock { uint cell_types[]; };

void main() {
  uint i = GlobalIndex();
  if (i >= uint(u.padded_cells)) return;
  grid[i] = cell_types[i] == SMOKE_CELL_SOLID ? SMOKE_SOLID_COUNT : 0u;
#if SMOKE_RELATIVE_HEAT
  grid[uint(u.padded_cells) + i] = 0u;
  if (i < 2u * uint(u.padded_y)) grid[2u * uint(u.padded_cells) + i] = 0u;
#endif
}
