// GpuSolver: the smoke model on the GPU through OpenGL ES 3.1 compute shaders
// (shaders/sim/*.comp), implementing sim::Solver with the formula of the reference solver
// (server/sim/reference_solver.cc) per particle, in float.
//
// Data stays on the GPU between steps: particles (x, y, z, heat and id), the density grid, the
// cell types, the attraction and bias tables. One Step(births) places the planned births in a
// shader (emit.comp, the CPU's PlaceBirth bit for bit; nothing but a few words per fire crosses
// the bus) and counts them into the grid, updates every particle (46, 40 or 26 samples), compacts away the exited ones
// (an order-preserving prefix sum, so results are deterministic) and rebuilds the grid (integer
// atomics). Only what is asked for comes back: ReadDensity / ReadDensityRegion the grid (or a
// box of it, optionally downsampled), ReadParticles the particles, and after a step in a room
// with open cells a 16-byte counter buffer (alive, exited). A cell map change (CellMap::version)
// re-uploads the cell types before the next step and selects the update shader's variant (rooms
// with no open cell skip the exit test and the compaction; rooms with no obstacle tell solid
// cells from their coordinates).
//
// Agreement with the CPU backends: same arithmetic order, but GLSL may contract a*b+c into FMAs
// and its exp and division differ from libm's in the last bits, so one step agrees with the
// reference to about 1e-6 m (tests/gpu/gpu_parity_test.cc states the tolerances).
//
// Each solver owns its EGL context (gl/egl_context.h) and makes it current on the calling thread at
// every call; not thread-safe, one caller at a time, as sim::Solver. Errors: Create fails with
// Unavailable when no usable device exists, Internal/NotFound when a shader does not build;
// Step and the reads with the named GL error (ResourceExhausted when GPU memory runs out,
// Unavailable when the context is lost). Unlike the CPU backends, a Step that fails part-way
// may leave the GPU state half-updated: recreate the solver (and restore its particles) then.
#ifndef SMOKE_SERVER_GPU_GPU_SOLVER_H_
#define SMOKE_SERVER_GPU_GPU_SOLVER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "gl/egl_context.h"
#include "server/sim/cell_map.h"
#include "server/sim/model_params.h"
#include "server/sim/solver.h"

namespace smoke::gpu {

struct GpuOptions {
  gl::EglOptions egl;
  // Particles the buffers hold before they first grow (they double as needed).
  int64_t initial_capacity = 4096;
};

// Seconds spent in each part of Step since the last reset, measured only while enabled
// (EnablePhaseTimings inserts glFinish between the parts, which costs some overlap).
struct PhaseTimings {
  double splat_s = 0.0;    // counting births and the moved particles into the grid
  double update_s = 0.0;   // the particle update
  double compact_s = 0.0;  // removing exited particles, with the counter read-back
  int64_t steps = 0;
};

// An interior box [lo, hi) of cells, read back in blocks of factor^3 cells (each output value
// the sum of the free cells of its block, blocks clipped at hi).
struct DensityRegion {
  int lo[3] = {0, 0, 0};
  int hi[3] = {0, 0, 0};
  int factor = 1;
};

class GpuSolver : public sim::Solver {
 public:
  // Creates a solver over `cells` (borrowed, must outlive it).
  static absl::StatusOr<std::unique_ptr<GpuSolver>> Create(const sim::CellMap& cells,
                                                           const sim::ModelParams& params,
                                                           const GpuOptions& options = {});

  // GL_RENDERER of the solver's context.
  virtual const std::string& renderer() const = 0;

  // The counts of `region`, x fastest: ceil((hi - lo) / factor) values per axis. InvalidArgument
  // for an empty box, one outside the interior or factor < 1.
  virtual absl::Status ReadDensityRegion(const DensityRegion& region,
                                         std::vector<uint32_t>* counts) const = 0;

  virtual void EnablePhaseTimings(bool on) = 0;
  virtual PhaseTimings phase_timings() const = 0;
  virtual void ResetPhaseTimings() = 0;
};

}  // namespace smoke::gpu

#endif  // SMOKE_SERVER_GPU_GPU_SOLVER_H_
