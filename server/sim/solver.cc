#include "server/sim/solver.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "server/sim/cpu_solver.h"
#include "server/sim/reference_solver.h"

namespace smoke::sim {

absl::StatusOr<std::unique_ptr<Solver>> CreateSolver(smoke::v1::Backend backend,
                                                     const CellMap& cells,
                                                     const ModelParams& params,
                                                     const SolverOptions& options) {
  switch (backend) {
    case smoke::v1::BACKEND_REFERENCE:
      return CreateReferenceSolver(cells, params);
    case smoke::v1::BACKEND_UNSPECIFIED:
    case smoke::v1::BACKEND_AUTO:
    case smoke::v1::BACKEND_CPU:
      return CreateCpuSolver(cells, params, options.threads);
    case smoke::v1::BACKEND_GPU:
      return absl::UnavailableError(
          "backend gpu: this build has no GPU backend; use cpu, reference or auto");
    default:
      return absl::InvalidArgumentError(absl::StrCat("unknown backend ", backend));
  }
}

absl::Status CheckParticles(const CellMap& cells, const ParticleSet& particles) {
  const size_t n = particles.x.size();
  if (particles.y.size() != n || particles.z.size() != n || particles.heat.size() != n ||
      particles.id.size() != n) {
    return absl::InvalidArgumentError("particles: x, y, z, heat and id differ in length");
  }
  for (size_t i = 0; i < n; ++i) {
    if (!cells.MayHoldParticle(cells.IndexOf(particles.x[i], particles.y[i], particles.z[i]))) {
      return absl::InvalidArgumentError(absl::StrCat(
          "particles[", i, "]: (", particles.x[i], ", ", particles.y[i], ", ", particles.z[i],
          ") m is not in a free cell"));
    }
    if (!std::isfinite(particles.heat[i])) {
      return absl::InvalidArgumentError(absl::StrCat("particles[", i, "].heat: not finite"));
    }
  }
  return absl::OkStatus();
}

}  // namespace smoke::sim
