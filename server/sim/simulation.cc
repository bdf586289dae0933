#include "server/sim/simulation.h"

#include "absl/strings/str_cat.h"

namespace smoke::sim {

absl::StatusOr<std::unique_ptr<Simulation>> Simulation::Create(
    const smoke::v1::Scenario& scenario, const SolverOptions& options) {
  absl::StatusOr<ModelParams> params = ModelParams::FromSettings(scenario.settings());
  if (!params.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("settings.", params.status().message()));
  }
  absl::StatusOr<CellMap> cells = CellMap::Build(scenario.room());
  if (!cells.ok()) return cells.status();
  if (absl::Status st = params->CheckStepLength(scenario.room().cell_size_m()); !st.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("settings.", st.message()));
  }

  std::unique_ptr<Simulation> sim(new Simulation());
  sim->params_ = *params;
  sim->cells_ = std::make_unique<CellMap>(*std::move(cells));
  sim->emitter_ = std::make_unique<Emitter>(*sim->cells_, sim->params_.seed, scenario.fires());
  const SolverFactory& factory = options.factory ? options.factory : SolverFactory(CreateSolver);
  absl::StatusOr<std::unique_ptr<Solver>> solver =
      factory(sim->params_.backend, *sim->cells_, sim->params_, options);
  if (!solver.ok()) return solver.status();
  sim->solver_ = *std::move(solver);
  sim->events_.assign(scenario.events().begin(), scenario.events().end());
  return sim;
}

absl::Status Simulation::ApplyEvent(const smoke::v1::Event& event) {
  switch (event.action_case()) {
    case smoke::v1::Event::kIgniteFire:
      return emitter_->Ignite(event.ignite_fire().fire());
    case smoke::v1::Event::kChangeFire:
      return emitter_->SetRate(event.change_fire().fire(),
                               event.change_fire().emission_particles_per_s());
    case smoke::v1::Event::kExtinguishFire:
      return emitter_->Extinguish(event.extinguish_fire().fire());
    case smoke::v1::Event::kSetOpening:
      return cells_->SetOpening(event.set_opening().opening(), event.set_opening().open());
    case smoke::v1::Event::ACTION_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError("event without an action");
}

absl::Status Simulation::Step() {
  // Half a step of slack, so that an event at t lands on the step that starts nearest t.
  const double due = time_s() + 0.5 * params_.dt_s;
  while (next_event_ < events_.size() && events_[next_event_].time_s() < due) {
    const smoke::v1::Event& event = events_[next_event_];
    if (absl::Status st = ApplyEvent(event); !st.ok()) {
      return absl::Status(st.code(),
                          absl::StrCat("events[", next_event_, "] at ", event.time_s(), " s: ",
                                       st.message()));
    }
    ++next_event_;
  }
  if (solver_->alive() > 0 || emitter_->any_burning()) {
    emitter_->Plan(step_, params_.dt_s, params_.particle_budget - solver_->alive(), &births_);
    if (absl::Status st = solver_->Step(births_); !st.ok()) return st;
  }
  ++step_;
  return absl::OkStatus();
}

absl::Status Simulation::RunUntil(double t_s) {
  while (time_s() < t_s - 1e-9) {
    if (absl::Status st = Step(); !st.ok()) return st;
  }
  return absl::OkStatus();
}

SimCounters Simulation::counters() const {
  return {emitter_->emitted(), solver_->alive(), solver_->exited(), emitter_->refused()};
}

}  // namespace smoke::sim
