// Simulation: one room's smoke, stepped on simulated time. Owns the cell map, the emitter and a
// solver backend, plays the scenario's timed events, and offers the live controls the server
// and the scenario scripts use (fires, openings).
//
//   absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(scenario);
//   while ((*sim)->time_s() < 60.0) RETURN_IF_ERROR((*sim)->Step());
//
// Step order: events due by the start of the step are applied (in file order), the fires emit,
// the solver steps, time advances by dt. A room with no particles and no burning fire skips the
// solver entirely. Not thread-safe: one owner at a time (the server gives each room one).
#ifndef SMOKE_SERVER_SIM_SIMULATION_H_
#define SMOKE_SERVER_SIM_SIMULATION_H_

#include <cstdint>
#include <memory>
#include "absl/strings/string_view.h"
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/sim/cell_map.h"
#include "server/sim/emitter.h"
#include "server/sim/model_params.h"
#include "server/sim/solver.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::sim {

struct SimCounters {
  int64_t emitted = 0;
  int64_t alive = 0;
  int64_t exited = 0;
  int64_t refused = 0;  // not emitted because the room was at its particle budget
};

class Simulation {
 public:
  // `scenario` must have passed scenario::ValidateScenario; Create re-checks what it relies on
  // (InvalidArgument) and fails with Unavailable when the requested backend cannot run here.
  // The solver comes from options.factory (default: CreateSolver, the CPU backends).
  static absl::StatusOr<std::unique_ptr<Simulation>> Create(const smoke::v1::Scenario& scenario,
                                                            const SolverOptions& options = {});

  // Advances one dt. Errors: those of the events being applied (the scenario was validated, so
  // only a solver failure in practice) and of Solver::Step.
  absl::Status Step();
  // Steps until time_s() >= t_s.
  absl::Status RunUntil(double t_s);

  double time_s() const { return static_cast<double>(step_) * params_.dt_s; }
  uint64_t step_index() const { return step_; }
  SimCounters counters() const;

  const CellMap& cells() const { return *cells_; }
  const ModelParams& params() const { return params_; }
  const Solver& solver() const { return *solver_; }
  Solver& solver() { return *solver_; }

  // Live controls; NotFound for unknown names, InvalidArgument for bad values.
  absl::Status IgniteFire(absl::string_view fire) { return emitter_->Ignite(fire); }
  absl::Status ExtinguishFire(absl::string_view fire) { return emitter_->Extinguish(fire); }
  absl::Status SetFireRate(absl::string_view fire, double particles_per_s) {
    return emitter_->SetRate(fire, particles_per_s);
  }
  absl::Status SetOpening(absl::string_view opening, bool open) {
    return cells_->SetOpening(opening, open);
  }

 private:
  Simulation() = default;
  absl::Status ApplyEvent(const smoke::v1::Event& event);

  ModelParams params_;
  std::unique_ptr<CellMap> cells_;  // heap-held: the solver and emitter keep references
  std::unique_ptr<Emitter> emitter_;
  std::unique_ptr<Solver> solver_;
  std::vector<smoke::v1::Event> events_;
  size_t next_event_ = 0;
  uint64_t step_ = 0;
  EmissionPlan births_;  // the step's plan, reused
};

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_SIMULATION_H_
