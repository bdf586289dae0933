#include "server/backends/backend_factory.h"

#include <cstdio>
#include <string>

#include "absl/strings/str_cat.h"
#include "server/gpu/gpu_solver.h"

namespace smoke::backends {
namespace {

void LogChoice(const std::string& line) { std::fprintf(stderr, "smoke: solver backend %s\n", line.c_str()); }

absl::StatusOr<std::unique_ptr<sim::Solver>> CreateGpu(const sim::CellMap& cells,
                                                       const sim::ModelParams& params,
                                                       bool allow_software) {
  gpu::GpuOptions options;
  options.egl.allow_software = allow_software;
  absl::StatusOr<std::unique_ptr<gpu::GpuSolver>> solver =
      gpu::GpuSolver::Create(cells, params, options);
  if (!solver.ok()) {
    return absl::Status(solver.status().code(),
                        absl::StrCat("backend gpu: ", solver.status().message()));
  }
  LogChoice(absl::StrCat("gpu (renderer: ", (*solver)->renderer(), ")"));
  return std::unique_ptr<sim::Solver>(*std::move(solver));
}

}  // namespace

absl::StatusOr<std::unique_ptr<sim::Solver>> CreateAnySolver(smoke::v1::Backend backend,
                                                             const sim::CellMap& cells,
                                                             const sim::ModelParams& params,
                                                             const sim::SolverOptions& options) {
  switch (backend) {
    case smoke::v1::BACKEND_GPU:
      return CreateGpu(cells, params, /*allow_software=*/true);
    case smoke::v1::BACKEND_UNSPECIFIED:
    case smoke::v1::BACKEND_AUTO: {
      absl::StatusOr<std::unique_ptr<sim::Solver>> gpu =
          CreateGpu(cells, params, /*allow_software=*/false);
      if (gpu.ok()) return gpu;
      absl::StatusOr<std::unique_ptr<sim::Solver>> cpu =
          sim::CreateSolver(smoke::v1::BACKEND_CPU, cells, params, options);
      if (cpu.ok()) LogChoice(absl::StrCat("cpu (auto: ", gpu.status().message(), ")"));
      return cpu;
    }
    case smoke::v1::BACKEND_CPU:
    case smoke::v1::BACKEND_REFERENCE: {
      absl::StatusOr<std::unique_ptr<sim::Solver>> solver =
          sim::CreateSolver(backend, cells, params, options);
      if (solver.ok()) LogChoice(std::string((*solver)->name()));
      return solver;
    }
    default:
      return absl::InvalidArgumentError(absl::StrCat("settings.backend: unknown backend ", backend));
  }
}

sim::SolverFactory AnySolverFactory() { return &CreateAnySolver; }

}  // namespace smoke::backends
