// The solver suite (tests/support/solver_suite.h) on the CPU backends: the reference, and the
// optimised one with one and with several threads.
#include "server/sim/solver.h"

#include <string>

#include "gtest/gtest.h"
#include "tests/support/solver_suite.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::SolverBackendCase;
using ::smoke::testing::SolverBackendCaseName;
using ::smoke::testing::SolverSuite;

SolverBackendCase Cpu(const std::string& name, smoke::v1::Backend backend, int threads) {
  SolverBackendCase c;
  c.name = name;
  c.make = [backend, threads](const CellMap& cells, const ModelParams& params) {
    return CreateSolver(backend, cells, params, SolverOptions(threads));
  };
  return c;
}

INSTANTIATE_TEST_SUITE_P(CpuBackends, SolverSuite,
                         ::testing::Values(Cpu("reference", smoke::v1::BACKEND_REFERENCE, 1),
                                           Cpu("cpu_1_thread", smoke::v1::BACKEND_CPU, 1),
                                           Cpu("cpu_3_threads", smoke::v1::BACKEND_CPU, 3)),
                         SolverBackendCaseName);

}  // namespace
}  // namespace smoke::sim
