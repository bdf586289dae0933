// Bindings of the simulation compute shaders, declared once for GLSL ES 3.10 and C++.
//
// GLSL: the shader loader (server/gpu/compute_program.h) replaces `#include "sim_bindings.h"` by
// this file, where GL_ES is defined. C++: `#include "shaders/sim/sim_bindings.h"`, where the
// structs live in smoke::gpu::bindings. Binding numbers are macros because GLSL ES 3.10 takes
// only literals in layout qualifiers. Every struct holds 4-byte scalars and scalar arrays only,
// so its std140 (uniform) and std430 (storage) layout is the C++ one; server/gpu/gpu_solver.cc
// static_asserts the sizes and offsets.
#ifndef SMOKE_SHADERS_SIM_SIM_BINDINGS_H_
#define SMOKE_SHADERS_SIM_SIM_BINDINGS_H_

// Invocations per workgroup of every simulation kernel; also the compaction's scan block.
#define SMOKE_WORKGROUP_SIZE 256
// Workgroups per dispatch row: larger dispatches use a second dimension (GLES 3.1 guarantees
// 65535 per dimension).
#define SMOKE_MAX_GROUPS_X 65535
// Halo cells around the interior (CellMap::kHalo).
#define SMOKE_HALO 3
// Slots in the sample table (46 samples, rounded up).
#define SMOKE_SAMPLE_SLOTS 48
// Grid value of a solid cell (ModelTables::kSolidCount).
#define SMOKE_SOLID_COUNT 0xFFFFFFFFu
// Cell types as uploaded (CellType).
#define SMOKE_CELL_FREE 0u
#define SMOKE_CELL_SOLID 1u
#define SMOKE_CELL_OPEN 2u

// Shader storage buffer bindings.
#define SMOKE_SSBO_PARTICLES 0      // vec4 (x, y, z, heat) per particle, metres
#define SMOKE_SSBO_IDS 1            // uint id per particle
#define SMOKE_SSBO_GRID 2           // uint count per padded cell (SMOKE_SOLID_COUNT: solid),
                                    // then (SMOKE_RELATIVE_HEAT) its heat units per padded cell,
                                    // and per cell layer (padded y) its particles' row heat
                                    // units, their count and its free cells (uploaded)
#define SMOKE_SSBO_CELL_TYPES 3     // uint SMOKE_CELL_* per padded cell
#define SMOKE_SSBO_ATTRACTION 4     // float f by particle count
#define SMOKE_SSBO_SAMPLES 5        // SampleTable
#define SMOKE_SSBO_KEEP 6           // uint 1 (stays) or 0 (exited) per particle
#define SMOKE_SSBO_PREFIX 7         // uint exclusive prefix of KEEP within its scan block
#define SMOKE_SSBO_BLOCK_SUMS 8     // uint per scan block: its sum, then its exclusive prefix
#define SMOKE_SSBO_COUNTERS 9       // Counters
#define SMOKE_SSBO_PARTICLES_OUT 10 // compaction targets
#define SMOKE_SSBO_IDS_OUT 11
#define SMOKE_SSBO_OUTPUT 12        // uint results: gathered density, test hashes
// Uniform buffer bindings.
#define SMOKE_UBO_STEP 0            // StepParams
// Highest binding used, plus one: the context must offer this many of each.
#define SMOKE_SSBO_BINDINGS_USED 13

#ifndef GL_ES
#include <cstdint>
namespace smoke::gpu::bindings {
using uint = uint32_t;
#endif

// Per-dispatch parameters (one uniform buffer, rewritten before each dispatch).
struct StepParams {
  int first_particle;   // particles [first_particle, particle_count) are processed
  int particle_count;
  int stride_y;         // CellMap::stride_y()
  int stride_z;
  int nx;               // interior cells
  int ny;
  int nz;
  int attraction_size;  // entries of the attraction table
  float inv_cell_size;  // 1 / h, per metre
  float cell_size_m;
  float u_dt_m;         // speed_scale * dt
  float dt_over_tau;    // dt / heat_decay_s
  float thin_factor;    // thin_cooling_factor
  float inv_rho0;       // 1 / target particles per cell
  int padded_cells;
  int block_count;      // compaction scan blocks
  int region_lo_x;      // density gather: first interior cell of the region
  int region_lo_y;
  int region_lo_z;
  int region_factor;    // cells per output cell along each axis
  int out_nx;           // output cells of the gather
  int out_ny;
  int out_nz;
  int region_hi_x;      // density gather: one past the region's last interior cell
  int region_hi_y;
  int region_hi_z;
  uint rng_seed_lo;     // rng_hash test kernel and emit: seed, streams a (step) and b (fire)
  uint rng_seed_hi;
  uint rng_a;
  uint rng_b;
  uint emit_first_id;   // emit: the burst's first id (EmissionPlan::Burst)
  float emit_x_m;       // emit: burner centre, base height of its cell layer, half side
  float emit_z_m;
  float emit_base_y_m;
  float emit_half_side_m;
  float kick_m;         // update: turbulent kick amplitude (particle_motion.h); rng_seed and
                        // rng_a (the step) name its stream
  float emit_column_m;  // emit: height of the birth column above the burner's half cell
  float rho0;           // target particles per cell (update: ModelTables::Warmth)
  int padded_y;         // cell layers of the padded grid (CellMap::padded_y())
  float pad2;
};

// The sample pattern and the bias table (SamplePattern, ModelTables), one entry per sample.
struct SampleTable {
  int step_offset[SMOKE_SAMPLE_SLOTS];  // grid index offset of one step (s / level)
  int level[SMOKE_SAMPLE_SLOTS];
  float dx[SMOKE_SAMPLE_SLOTS];         // the sample vector, cells
  float dy[SMOKE_SAMPLE_SLOTS];
  float dz[SMOKE_SAMPLE_SLOTS];
  float attract_base[SMOKE_SAMPLE_SLOTS];
  float attract_slope[SMOKE_SAMPLE_SLOTS];
  float repel_base[SMOKE_SAMPLE_SLOTS];
  float repel_slope[SMOKE_SAMPLE_SLOTS];
};

// What the host reads back after a step: a few words, not the particles.
struct Counters {
  uint alive;   // particles kept by the last compaction
  uint exited;  // particles that left in the last update
  uint pad0;
  uint pad1;
};

#ifndef GL_ES
}  // namespace smoke::gpu::bindings
#endif

#endif  // SMOKE_SHADERS_SIM_SIM_BINDINGS_H_
