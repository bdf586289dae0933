// Shared by the simulation kernels: the per-dispatch parameters, the invocation index, and the
// cell lookup that server/sim/cell_map.h defines (CellOf, Index), line for line.
// Needs sim_bindings.h first.

layout(std140, binding = SMOKE_UBO_STEP) uniform StepBlock { StepParams u; };

// The flat invocation index of a 1-D range dispatched as rows of SMOKE_MAX_GROUPS_X workgroups.
uint GlobalIndex() {
  uint group = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
  return group * uint(SMOKE_WORKGROUP_SIZE) + gl_LocalInvocationID.x;
}
uint GroupIndex() { return gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x; }

// CellMap::AxisCell: floor(p / h), clamped to the padded grid (NaN reads as the low end).
int AxisCell(float p_m, int n) {
  float c = floor(p_m * u.inv_cell_size);
  if (!(c >= float(-SMOKE_HALO))) return -SMOKE_HALO;
  if (!(c < float(n + SMOKE_HALO))) return n + SMOKE_HALO - 1;
  return int(c);
}

ivec3 CellOf(vec3 p_m) { return ivec3(AxisCell(p_m.x, u.nx), AxisCell(p_m.y, u.ny), AxisCell(p_m.z, u.nz)); }

// CellMap::Index.
int CellIndex(ivec3 c) {
  return (c.x + SMOKE_HALO) + u.stride_y * (c.y + SMOKE_HALO) + u.stride_z * (c.z + SMOKE_HALO);
}
