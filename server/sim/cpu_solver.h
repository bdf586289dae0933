// CpuSolver: the optimised CPU backend. Same model and contract as the reference (solver.h);
// how it gets its speed:
//   * particles are kept sorted by cell (a stable counting sort every few steps), so neighbours
//     in memory read the same grid cells;
//   * every term of the update except the heat depends only on the particle's cell, and the
//     bias is linear in heat, so each run of particles in one cell shares one 46-sample sum
//     (a(h) = a0 + h a1) and one heat-decay factor;
//   * samples are flat index offsets into a haloed grid: no bounds checks;
//   * the grid is cleared and recounted only over the box that held particles, and an empty
//     room with no births does nothing;
//   * a particle whose cell and neighbours are all free moves without collision tests;
//   * the update runs on a ThreadPool in fixed chunks and records each particle's new cell,
//     so the recount is one pass of increments.
// Results are bit-identical across runs and thread counts: the per-particle arithmetic does not
// depend on the chunking, counts are integers, and compaction and sorting are serial and stable.
// They agree with the reference to float rounding (the per-cell sum groups terms differently).
#ifndef SMOKE_SERVER_SIM_CPU_SOLVER_H_
#define SMOKE_SERVER_SIM_CPU_SOLVER_H_

#include <memory>

#include "server/sim/solver.h"

namespace smoke::sim {

std::unique_ptr<Solver> CreateCpuSolver(const CellMap& cells, const ModelParams& params,
                                        int threads);

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_CPU_SOLVER_H_
