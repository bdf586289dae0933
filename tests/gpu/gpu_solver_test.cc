// The solver suite (tests/support/solver_suite.h) on the GPU backend, on whatever EGL device the
// machine has (llvmpipe in CI), made through backends::CreateAnySolver like the binaries make it.
#include <string>

#include "gtest/gtest.h"
#include "server/backends/backend_factory.h"
#include "tests/gpu/gpu_test_env.h"
#include "tests/support/solver_suite.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::SolverBackendCase;
using ::smoke::testing::SolverBackendCaseName;
using ::smoke::testing::SolverSuite;

SolverBackendCase Gpu() {
  SolverBackendCase c;
  c.name = "gpu";
  c.make = [](const CellMap& cells,
              const ModelParams& params) -> absl::StatusOr<std::unique_ptr<Solver>> {
    absl::StatusOr<std::unique_ptr<Solver>> solver =
        backends::CreateAnySolver(smoke::v1::BACKEND_GPU, cells, params, SolverOptions(2));
    if (solver.ok() && (*solver)->name() != "gpu") {
      return absl::InternalError("BACKEND_GPU made a non-GPU solver");
    }
    return solver;
  };
  c.skip_reason = [] {
    return ::smoke::testing::GpuTestsOff() ? std::string("SMOKE_GPU_TESTS=off") : std::string();
  };
  return c;
}

INSTANTIATE_TEST_SUITE_P(GpuBackend, SolverSuite, ::testing::Values(Gpu()),
                         SolverBackendCaseName);

}  // namespace
}  // namespace smoke::sim
