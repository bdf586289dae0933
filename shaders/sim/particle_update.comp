#version 310 es
// The particle update of server/sim/reference_solver.cc, one invocation per particle:
//   a = sum_j s_j f(rho_j) w_j(heat) / sum_j |f(rho_j)|, x += a u dt (sub-stepped, see Move),
// and own-cell heat decay. Writes the particle in place and its KEEP flag (0: it left through an
// open cell), and counts the exits.
//
// Variants (defined by the loader after #version):
//   SMOKE_SAMPLE_COUNT    26, 40 or 46 (sample levels 1, 2, 3)
//   SMOKE_NO_FLUX_WALLS   1: a sample in a solid cell reads a free cell (the wall rules below)
//                         0: it reads f = -1 (WallMode::kSaturated)
//   SMOKE_MIRROR_WALLS    1: the mirror image in the wall (WallMode::kMirror), else the last
//                         free cell before the wall (WallMode::kNoFlux)
//   SMOKE_HAS_OPENINGS    0: the map has no open cell, so no move can exit (and the host
//                         skips the compaction)
//   SMOKE_HAS_OBSTACLES   0: every interior cell is free, so a move's cell type follows from its
//                         coordinates (only halo cells, solid or open, are read, and with no
//                         openings none are)
//   SMOKE_HAS_OUTFLOW     1: the cell-types buffer carries each cell's flow move along x, y
//                         and z after the types (a room with a side-wall opening or the
//                         compression flow; gpu_solver.cc)
//   SMOKE_HAS_CEILING_JET 1: it carries each cell's ceiling-jet move along x and z after those
//                         (a room with a physical fire), from word SMOKE_JET_WORD x padded_cells
//   SMOKE_RELATIVE_HEAT   1: BiasMode::kRelative; the grid buffer holds each cell's heat units
//                         after the counts, then each cell layer's heat, count and free cells
//                         (grid_splat.comp), and sample j's bias takes the heat less the cooler
//                         of cell own + s_j and its layer (ModelTables::Warmth, RowWarmth)
#include "sim_bindings.h"
#include "sim_common.glsl"
#include "counter_rng.glsl"

#ifndef SMOKE_RELATIVE_HEAT
#define SMOKE_RELATIVE_HEAT 0
#endif
#ifndef SMOKE_SAMPLE_COUNT
#define SMOKE_SAMPLE_COUNT 46
#endif
#ifndef SMOKE_NO_FLUX_WALLS
#define SMOKE_NO_FLUX_WALLS 1
#endif
#ifndef SMOKE_MIRROR_WALLS
#define SMOKE_MIRROR_WALLS 1
#endif
#ifndef SMOKE_HAS_OPENINGS
#define SMOKE_HAS_OPENINGS 1
#endif
#ifndef SMOKE_HAS_OBSTACLES
#define SMOKE_HAS_OBSTACLES 1
#endif
#ifndef SMOKE_HAS_OUTFLOW
#define SMOKE_HAS_OUTFLOW 0
#endif
#ifndef SMOKE_HAS_CEILING_JET
#define SMOKE_HAS_CEILING_JET 0
#endif
#ifndef SMOKE_JET_WORD
#define SMOKE_JET_WORD 1
#endif
// server/sim/particle_motion.h: kMaxSubSteps.
#define SMOKE_MAX_SUB_STEPS 16

layout(local_size_x = SMOKE_WORKGROUP_SIZE) in;
layout(std430, binding = SMOKE_SSBO_PARTICLES) buffer ParticlesBlock { vec4 particles[]; };
layout(std430, binding = SMOKE_SSBO_IDS) readonly buffer IdsBlock { uint ids[]; };
layout(std430, binding = SMOKE_SSBO_GRID) readonly buffer GridBlock { uint grid[]; };
layout(std430, binding = SMOKE_SSBO_CELL_TYPES) readonly buffer TypesBlock { uint cell_types[]; };
layout(std430, binding = SMOKE_SSBO_ATTRACTION) readonly buffer AttractionBlock { float attraction[]; };
layout(std430, binding = SMOKE_SSBO_SAMPLES) readonly buffer SamplesBlock { SampleTable samples; };
layout(std430, binding = SMOKE_SSBO_KEEP) writeonly buffer KeepBlock { uint keep[]; };
layout(std430, binding = SMOKE_SSBO_COUNTERS) buffer CountersBlock { Counters counters; };

// ModelTables::F: counts past the table's end read its last entry.
float F(uint count) { return attraction[min(count, uint(u.attraction_size - 1))]; }

// ModelTables::SampleF for the sample `level` steps of `step` away from cell `own`.
float SampleF(int own, int level, int step) {
  uint count = grid[own + level * step];
  if (count != SMOKE_SOLID_COUNT) return F(count);
#if SMOKE_NO_FLUX_WALLS
  int wall = 1;
  while (grid[own + wall * step] != SMOKE_SOLID_COUNT) ++wall;
#if SMOKE_MIRROR_WALLS
  count = grid[own + (2 * wall - 1 - level) * step];
  if (count != SMOKE_SOLID_COUNT) return F(count);
#endif
  return F(grid[own + (wall - 1) * step]);
#else
  return -1.0;
#endif
}

// The type of cell c (CellMap::Type).
uint CellType(ivec3 c) {
#if !SMOKE_HAS_OBSTACLES
  if (all(greaterThanEqual(c, ivec3(0))) && all(lessThan(c, ivec3(u.nx, u.ny, u.nz)))) {
    return SMOKE_CELL_FREE;
  }
#if !SMOKE_HAS_OPENINGS
  return SMOKE_CELL_SOLID;
#endif
#endif
  return cell_types[CellIndex(c)];
}

// server/sim/particle_motion.h: MoveParticle. Returns true when the particle entered an open
// cell (its position is then the last free one).
bool Move(inout vec3 pos_m, vec3 d_m) {
  if (any(isnan(d_m)) || any(isinf(d_m))) return false;
  float longest = max(max(abs(d_m.x), abs(d_m.y)), abs(d_m.z));
  int n = clamp(int(ceil(longest / u.cell_size_m)), 1, SMOKE_MAX_SUB_STEPS);
  float inv_n = 1.0 / float(n);
  float step[3] = float[3](d_m.x * inv_n, d_m.y * inv_n, d_m.z * inv_n);
  float pos[3] = float[3](pos_m.x, pos_m.y, pos_m.z);
  int extent[3] = int[3](u.nx, u.ny, u.nz);
  int cell[3] = int[3](AxisCell(pos[0], extent[0]), AxisCell(pos[1], extent[1]),
                       AxisCell(pos[2], extent[2]));
  bool exited = false;
  for (int s = 0; s < n && !exited; ++s) {
    for (int axis = 0; axis < 3; ++axis) {
      if (step[axis] == 0.0) continue;
      float old = pos[axis];
      pos[axis] = old + step[axis];
      int moved_to = AxisCell(pos[axis], extent[axis]);
      if (moved_to == cell[axis]) continue;
      int was = cell[axis];
      cell[axis] = moved_to;
      uint type = CellType(ivec3(cell[0], cell[1], cell[2]));
      if (type == SMOKE_CELL_SOLID) {
        pos[axis] = old;
        cell[axis] = was;
        step[axis] = 0.0;
      }
#if SMOKE_HAS_OPENINGS
      else if (type == SMOKE_CELL_OPEN) {
        pos[axis] = old;
        exited = true;
        break;
      }
#endif
    }
  }
  pos_m = vec3(pos[0], pos[1], pos[2]);
  return exited;
}

void main() {
  uint i = GlobalIndex();
  if (i >= uint(u.particle_count)) return;
  vec4 p = particles[i];
  int own = CellIndex(CellOf(p.xyz));
  float own_count = float(grid[own]);
  float num_x = 0.0;
  float num_y = 0.0;
  float num_z = 0.0;
  float den = 0.0;
  for (int j = 0; j < SMOKE_SAMPLE_COUNT; ++j) {
    float f = SampleF(own, samples.level[j], samples.step_offset[j]);
    float excess = p.w;
#if SMOKE_RELATIVE_HEAT
    int at = own + samples.level[j] * samples.step_offset[j];
    float cell_warmth = float(grid[u.padded_cells + at]) * (1.0 / 65536.0) / max(float(grid[at]), u.rho0);
    int layer = 2 * u.padded_cells + (at / u.stride_y) % u.padded_y;
    float layer_warmth = float(grid[layer]) * (1.0 / 256.0) /
        max(float(grid[layer + u.padded_y]), u.rho0 * float(max(grid[layer + 2 * u.padded_y], 1u)));
    excess -= min(cell_warmth, layer_warmth);
#endif
    float bias = f >= 0.0 ? samples.attract_base[j] + excess * samples.attract_slope[j]
                          : samples.repel_base[j] + excess * samples.repel_slope[j];
    float w = f * bias;
    num_x += samples.dx[j] * w;
    num_y += samples.dy[j] * w;
    num_z += samples.dz[j] * w;
    den += abs(f);
  }
  float inv_den = den > 0.0 ? 1.0 / den : 0.0;
  // HeatDecay: thin surroundings cool faster.
  float thin = max(0.0, 1.0 - own_count * u.inv_rho0);
  float heat = p.w * exp(-u.dt_over_tau * (1.0 + u.thin_factor * thin));
  vec3 d = vec3(num_x * inv_den * u.u_dt_m, num_y * inv_den * u.u_dt_m,
                num_z * inv_den * u.u_dt_m);
#if SMOKE_HAS_OUTFLOW
  // The cell's flow, the vent flow towards the open side-wall openings plus the compression
  // flow (CellMap::OutflowVelocity): the moves per step along x, y and z follow the cell types
  // (gpu_solver.cc).
  d.x += uintBitsToFloat(cell_types[u.padded_cells + own]);
  d.y += uintBitsToFloat(cell_types[2 * u.padded_cells + own]);
  d.z += uintBitsToFloat(cell_types[3 * u.padded_cells + own]);
#endif
#if SMOKE_HAS_CEILING_JET
  // The ceiling jet (CellMap::SetCeilingJets): ((v dt) * flux) * heat, flux as
  // particle_motion.h's CeilingJetFlux, with the heat before this step's decay.
  float flux = 1.0 / max(1.0, own_count * u.inv_rho0);
  d.x += uintBitsToFloat(cell_types[SMOKE_JET_WORD * u.padded_cells + own]) * flux * p.w;
  d.z += uintBitsToFloat(cell_types[(SMOKE_JET_WORD + 1) * u.padded_cells + own]) * flux * p.w;
#endif
  if (u.kick_m > 0.0) {
    // particle_motion.h: AddTurbulentKick (stream b = kKickStream).
    uint id = ids[i];
    for (uint axis = 0u; axis < 3u; ++axis) {
      float r = UnitFloat(CounterHash(u.rng_seed_lo, u.rng_seed_hi, u.rng_a, 0xFFFFFFFFu,
                                      3u * id + axis));
      d[axis] += u.kick_m * (2.0 * r - 1.0);
    }
  }
  vec3 pos = p.xyz;
  bool exited = Move(pos, d);
  particles[i] = vec4(pos, heat);
  keep[i] = exited ? 0u : 1u;
  if (exited) atomicAdd(counters.exited, 1u);
}
