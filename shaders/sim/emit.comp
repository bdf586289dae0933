#version 310 es
// The births of one burst of an EmissionPlan (server/sim/emission_plan.h), one invocation per
// birth: particle k of the burst is written at particles[first_particle + k] (k in
// [0, particle_count - first_particle)) with heat 1 and id emit_first_id + k, placed by
// PlaceBirth line for line, so the births equal the CPU backends' bit for bit. Where the driver
// offers it, `precise` keeps the compiler from contracting a*b+c into an FMA, which PlaceBirth's
// C++ does not do.
#if defined(GL_EXT_gpu_shader5)
#extension GL_EXT_gpu_shader5 : require
#define SMOKE_PRECISE precise
#elif defined(GL_OES_gpu_shader5)
#extension GL_OES_gpu_shader5 : require
#define SMOKE_PRECISE precise
#else
#define SMOKE_PRECISE
#endif
#include "sim_bindings.h"
#include "sim_common.glsl"
#include "counter_rng.glsl"

layout(local_size_x = SMOKE_WORKGROUP_SIZE) in;
layout(std430, binding = SMOKE_SSBO_PARTICLES) writeonly buffer ParticlesBlock { vec4 particles[]; };
layout(std430, binding = SMOKE_SSBO_IDS) writeonly buffer IdsBlock { uint ids[]; };
layout(std430, binding = SMOKE_SSBO_CELL_TYPES) readonly buffer TypesBlock { uint cell_types[]; };

void main() {
  uint k = GlobalIndex();
  uint at = k + uint(u.first_particle);
  if (at >= uint(u.particle_count)) return;
  uint draw = 3u * k;
  float h = u.cell_size_m;
  float rx = UnitFloat(CounterHash(u.rng_seed_lo, u.rng_seed_hi, u.rng_a, u.rng_b, draw));
  float ry = UnitFloat(CounterHash(u.rng_seed_lo, u.rng_seed_hi, u.rng_a, u.rng_b, draw + 1u));
  float rz = UnitFloat(CounterHash(u.rng_seed_lo, u.rng_seed_hi, u.rng_a, u.rng_b, draw + 2u));
  SMOKE_PRECISE float ox = u.emit_half_side_m * (2.0 * rx - 1.0);
  SMOKE_PRECISE float x = u.emit_x_m + ox;
  SMOKE_PRECISE float rise = 0.5 * h + u.emit_column_m;
  SMOKE_PRECISE float oy = rise * ry;
  SMOKE_PRECISE float y = u.emit_base_y_m + oy;
  SMOKE_PRECISE float oz = u.emit_half_side_m * (2.0 * rz - 1.0);
  SMOKE_PRECISE float z = u.emit_z_m + oz;
  // A burner that overhangs a wall or an obstacle emits from its centre instead.
  if (cell_types[CellIndex(CellOf(vec3(x, y, z)))] != SMOKE_CELL_FREE) {
    x = u.emit_x_m;
    y = u.emit_base_y_m + 0.25 * h;
    z = u.emit_z_m;
  }
  particles[at] = vec4(x, y, z, 1.0);
  ids[at] = u.emit_first_id + k;
}
