#version 310 es
// Reads back a box of the density grid, optionally downsampled: output cell o holds the sum of
// the free cells of the interior box [lo + o f, lo + (o + 1) f) clipped to [lo, hi), f =
// region_factor. Output x fastest, then y, then z. One invocation per output cell.
#include "sim_bindings.h"
#include "sim_common.glsl"

layout(local_size_x = SMOKE_WORKGROUP_SIZE) in;
layout(std430, binding = SMOKE_SSBO_GRID) readonly buffer GridBlock { uint grid[]; };
layout(std430, binding = SMOKE_SSBO_CELL_TYPES) readonly buffer TypesBlock { uint cell_types[]; };
layout(std430, binding = SMOKE_SSBO_OUTPUT) writeonly buffer OutputBlock { uint result[]; };

void main() {
  uint o = GlobalIndex();
  uint out_cells = uint(u.out_nx * u.out_ny * u.out_nz);
  if (o >= out_cells) return;
  ivec3 oc = ivec3(int(o) % u.out_nx, (int(o) / u.out_nx) % u.out_ny, int(o) / (u.out_nx * u.out_ny));
  ivec3 lo = ivec3(u.region_lo_x, u.region_lo_y, u.region_lo_z) + oc * u.region_factor;
  ivec3 hi = min(lo + ivec3(u.region_factor), ivec3(u.region_hi_x, u.region_hi_y, u.region_hi_z));
  uint sum = 0u;
  for (int k = lo.z; k < hi.z; ++k) {
    for (int j = lo.y; j < hi.y; ++j) {
      for (int i = lo.x; i < hi.x; ++i) {
        int index = CellIndex(ivec3(i, j, k));
        if (cell_types[index] == SMOKE_CELL_FREE) sum += grid[index];
      }
    }
  }
  result[o] = sum;
}
