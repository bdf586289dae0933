// The solver test suite: every behaviour the Solver contract (server/sim/solver.h) promises,
// written once and run against every backend. Each test binary instantiates it with the backends
// it can build:
//
//   INSTANTIATE_TEST_SUITE_P(CpuBackends, SolverSuite,
//                            ::testing::Values(SolverBackendCase{"cpu", MakeCpu}),
//                            SolverBackendCaseName);
//
// tests/sim/solver_test.cc runs it on the reference and the cpu backends, tests/gpu/ on the GPU
// one. The suite's bodies live in solver_suite.cc, which each such test binary compiles.
#ifndef SMOKE_TESTS_SUPPORT_SOLVER_SUITE_H_
#define SMOKE_TESTS_SUPPORT_SOLVER_SUITE_H_

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "gtest/gtest.h"
#include "server/sim/cell_map.h"
#include "server/sim/model_params.h"
#include "server/sim/solver.h"

namespace smoke::testing {

struct SolverBackendCase {
  std::string name;  // the test-name suffix
  std::function<absl::StatusOr<std::unique_ptr<sim::Solver>>(const sim::CellMap&,
                                                             const sim::ModelParams&)>
      make;
  // Non-empty: skip every test with this reason (a GPU suite on a machine marked without EGL).
  std::function<std::string()> skip_reason = [] { return std::string(); };
};

inline std::string SolverBackendCaseName(
    const ::testing::TestParamInfo<SolverBackendCase>& param_info) {
  return param_info.param.name;
}

class SolverSuite : public ::testing::TestWithParam<SolverBackendCase> {
 protected:
  void SetUp() override {
    if (const std::string reason = GetParam().skip_reason(); !reason.empty()) {
      GTEST_SKIP() << reason;
    }
  }
  std::unique_ptr<sim::Solver> Make(const sim::CellMap& cells, const sim::ModelParams& params) {
    absl::StatusOr<std::unique_ptr<sim::Solver>> solver = GetParam().make(cells, params);
    EXPECT_TRUE(solver.ok()) << solver.status();
    if (!solver.ok()) return nullptr;
    return *std::move(solver);
  }
  // A fresh solver on `cells` given `particles`, stepped once with no births; the particles
  // after the step, or nullopt (with the failure recorded) when any of it fails.
  std::optional<sim::ParticleSet> StepOnce(const sim::CellMap& cells,
                                           const sim::ModelParams& params,
                                           const sim::ParticleSet& particles) {
    std::unique_ptr<sim::Solver> solver = Make(cells, params);
    if (solver == nullptr) return std::nullopt;
    sim::ParticleSet after;
    absl::Status status = solver->SetParticles(particles);
    if (status.ok()) status = solver->Step({});
    if (status.ok()) status = solver->ReadParticles(&after);
    EXPECT_TRUE(status.ok()) << status;
    if (!status.ok()) return std::nullopt;
    return after;
  }
  static sim::CellMap Build(const smoke::v1::Room& room) {
    absl::StatusOr<sim::CellMap> map = sim::CellMap::Build(room);
    EXPECT_TRUE(map.ok()) << map.status();
    return *std::move(map);
  }
};

}  // namespace smoke::testing

#endif  // SMOKE_TESTS_SUPPORT_SOLVER_SUITE_H_
