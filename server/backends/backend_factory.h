// Backend selection for every binary: the one place that knows all solver backends (reference
// and cpu from smoke_sim, gpu from smoke_gpu) and picks one for a scenario's SimSettings.backend.
//
//   BACKEND_REFERENCE, BACKEND_CPU: sim::CreateSolver.
//   BACKEND_GPU: the GLES compute solver on the first usable EGL device, llvmpipe included;
//     Unavailable (with what each EGL platform answered) when there is none.
//   BACKEND_AUTO, BACKEND_UNSPECIFIED: the GPU solver on a hardware device, else the cpu one.
//     Software GL (llvmpipe) is skipped: it runs on the same cores, slower than the cpu backend.
// The choice is logged to stderr in one line: "smoke: solver backend gpu (renderer: ...)" or
// "smoke: solver backend cpu (auto: gpu unavailable: ...)".
//
// Use it through Simulation::Create:
//   sim::SolverOptions options(threads);
//   options.factory = backends::AnySolverFactory();
//   auto sim = sim::Simulation::Create(scenario, options);
// Thread-safe: no shared state (each GPU solver owns its context).
#ifndef SMOKE_SERVER_BACKENDS_BACKEND_FACTORY_H_
#define SMOKE_SERVER_BACKENDS_BACKEND_FACTORY_H_

#include <memory>

#include "absl/status/statusor.h"
#include "server/sim/cell_map.h"
#include "server/sim/model_params.h"
#include "server/sim/solver.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::backends {

// Creates the solver `backend` names over `cells` (borrowed, must outlive it). Errors:
// Unavailable for BACKEND_GPU without a usable device, InvalidArgument for an unknown value,
// and those of the backend's creation.
absl::StatusOr<std::unique_ptr<sim::Solver>> CreateAnySolver(smoke::v1::Backend backend,
                                                             const sim::CellMap& cells,
                                                             const sim::ModelParams& params,
                                                             const sim::SolverOptions& options);

// CreateAnySolver as a sim::SolverFactory, for SolverOptions::factory.
sim::SolverFactory AnySolverFactory();

}  // namespace smoke::backends

#endif  // SMOKE_SERVER_BACKENDS_BACKEND_FACTORY_H_
