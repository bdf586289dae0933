// ReferenceSolver: the model exactly as the formula reads, one particle at a time, one thread,
// the whole grid cleared and recounted every step. It is the yardstick the fast backends are
// tested against, so it favours plainness over speed. Contract: see solver.h.
#ifndef SMOKE_SERVER_SIM_REFERENCE_SOLVER_H_
#define SMOKE_SERVER_SIM_REFERENCE_SOLVER_H_

#include <memory>

#include "server/sim/solver.h"

namespace smoke::sim {

std::unique_ptr<Solver> CreateReferenceSolver(const CellMap& cells, const ModelParams& params);

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_REFERENCE_SOLVER_H_
