// Solver: the one interface every backend of the model implements (reference, cpu, gpu). It
// owns the particles and the density grid; everything above it (the simulation, the server)
// talks to this interface only and never knows which backend runs.
//
// One Step(births):
//   1. the births of the plan are placed (PlaceBirth, emission_plan.h: every backend places
//      them bit for bit alike, the GPU in a shader), appended after the living particles with
//      heat 1 and the plan's ids, and counted into the grid;
//   2. every particle moves by a = sum_j s_j f(rho_j) w_j(heat) / sum_j |f(rho_j)| (see
//      model_tables.h) plus a turbulent kick (particle_motion.h, drawn from the params' seed,
//      the particle id and the number of moving steps since creation or the last
//      SetParticles), x += a u dt with sub-steps (particle_motion.h), and its heat decays;
//      particles that reach an open cell are removed and counted as exited;
//   3. the grid is rebuilt from the particles' new positions.
// So after a step the grid and the particles describe the same instant, and
// emitted = alive + exited holds whenever births only ever come from Step. An explicit state
// (a saved room, a test's particles) goes in through SetParticles instead.
//
// Solvers read the CellMap they were created with on every step (it must outlive them); after
// a cell changes type (CellMap::version() moves) the next step refreshes what depends on it.
// Not thread-safe: one caller at a time. Results are deterministic: the same calls give the
// same particles, bit for bit, on every run.
#ifndef SMOKE_SERVER_SIM_SOLVER_H_
#define SMOKE_SERVER_SIM_SOLVER_H_

#include <cstdint>
#include <functional>
#include <memory>
#include "absl/strings/string_view.h"
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/sim/cell_map.h"
#include "server/sim/emission_plan.h"
#include "server/sim/model_params.h"
#include "server/sim/particle_set.h"

namespace smoke::sim {

// What a solver counts besides its particles.
struct SolverCounters {
  int64_t exited = 0;  // Solver::exited()
  uint64_t moves = 0;  // Step calls that moved particles: the turbulent kicks' counter
};

class Solver {
 public:
  virtual ~Solver() = default;

  // "reference", "cpu" or "gpu".
  virtual absl::string_view name() const = 0;

  // Adds the births `births` plans (Emitter::Plan; `{}` for none) and advances the particles by
  // one dt. Fails only for backend trouble (Unavailable for a lost GPU, ResourceExhausted when
  // memory runs out); on failure the state is unchanged.
  virtual absl::Status Step(const EmissionPlan& births) = 0;

  virtual int64_t alive() const = 0;
  // Particles that left through openings since creation (or the last SetParticles).
  virtual int64_t exited() const = 0;

  // The particle count of every interior cell at the current instant, x fastest, then y, then z
  // (nx * ny * nz values).
  virtual absl::Status ReadDensity(std::vector<uint32_t>* counts) const = 0;
  // The particles at the current instant, in the backend's order (not necessarily birth order).
  virtual absl::Status ReadParticles(ParticleSet* out) const = 0;
  // Replaces the particles (restoring a saved room, or a test's initial state) and rebuilds the
  // grid; exited() restarts from 0. InvalidArgument when the arrays differ in length or a
  // particle is not in a free cell.
  virtual absl::Status SetParticles(const ParticleSet& particles) = 0;

  // What the solver counts besides its particles (a saved room keeps it with them).
  virtual SolverCounters counters() const = 0;
  // SetParticles, then the counters as they were when `particles` were read: a restored room's
  // next steps draw the kicks the saved one would have drawn. Errors as SetParticles.
  virtual absl::Status RestoreParticles(const ParticleSet& particles,
                                        const SolverCounters& counters) = 0;
};

struct SolverOptions;

// Makes the solver for a backend. Layers above the simulation (which may know backends this
// library does not, such as the GPU) pass their own to Simulation::Create.
using SolverFactory = std::function<absl::StatusOr<std::unique_ptr<Solver>>(
    smoke::v1::Backend backend, const CellMap& cells, const ModelParams& params,
    const SolverOptions& options)>;

struct SolverOptions {
  SolverOptions() = default;
  explicit SolverOptions(int worker_threads) : threads(worker_threads) {}

  // Worker threads for backends that use them; 0 picks the machine's hardware concurrency.
  int threads = 0;
  // Used by Simulation::Create; empty means CreateSolver below.
  SolverFactory factory;
};

// Creates the backend `backend` names over `cells` (borrowed, must outlive the solver).
// BACKEND_AUTO picks the fastest available one. Unavailable when the backend cannot run here
// (no GPU backend in this build, or no usable device).
absl::StatusOr<std::unique_ptr<Solver>> CreateSolver(smoke::v1::Backend backend,
                                                     const CellMap& cells,
                                                     const ModelParams& params,
                                                     const SolverOptions& options = {});

// Checks a particle set's shape and that every particle is where one may be (a free cell or a
// closed internal opening's, CellMap::MayHoldParticle); shared by the
// backends' SetParticles.
absl::Status CheckParticles(const CellMap& cells, const ParticleSet& particles);

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_SOLVER_H_
