// RoomSimulation: the service's one adapter onto the simulation (server/sim). Everything the
// rooms need from a sim::Simulation goes through this class, so that when the simulation's API
// grows (fire physics: heat-release rates, probe soot and visibility, SetFireHrr) only
// room_simulation.cc changes.
//
//   absl::StatusOr<std::unique_ptr<RoomSimulation>> sim =
//       RoomSimulation::Create(scenario, RoomSimulationOptions{});
//   RETURN_IF_ERROR((*sim)->Step());
//   std::vector<uint32_t> counts;
//   RETURN_IF_ERROR((*sim)->ReadDensity(&counts));       // only when a subscriber needs it
//   smoke::v1::FrameMetrics metrics;
//   RETURN_IF_ERROR((*sim)->FillMetrics(&metrics));      // layer, probes, fires, counts
//
// The scenario must have passed scenario::ValidateScenario. The service reads particles only
// through ReadDensity / ReadParticles (the Solver read API) and hands them to the codec.
//
// Thread-safety: not thread-safe; the owning Room serialises every call under its mutex. Calls
// that reach a GPU solver run on one process-wide GPU thread (EGL contexts are bound to
// threads), which also makes GPU rooms take turns on the GPU.
#ifndef SMOKE_SERVER_SERVICE_ROOM_SIMULATION_H_
#define SMOKE_SERVER_SERVICE_ROOM_SIMULATION_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "codec/axis_box.h"
#include "codec/particle_codec.h"
#include "server/sim/particle_set.h"
#include "server/sim/simulation_state.h"
#include "smoke/v1/frame.pb.h"
#include "smoke/v1/scenario.pb.h"
#include "smoke/v1/service.pb.h"
#include "smoke/v1/state.pb.h"

namespace smoke::sim {
class RoomObserver;
class Simulation;
}

namespace smoke::service {

struct RoomSimulationOptions {
  // Used when the scenario leaves settings.backend unspecified.
  smoke::v1::Backend default_backend = smoke::v1::BACKEND_AUTO;
  int solver_threads = 1;  // per room; rooms run side by side on the scheduler's threads
};

class RoomSimulation {
 public:
  // Errors: those of sim::Simulation::Create (Unavailable when the backend cannot run here).
  static absl::StatusOr<std::unique_ptr<RoomSimulation>> Create(
      const smoke::v1::Scenario& scenario, const RoomSimulationOptions& options);
  // A room saved by SaveState, continuing where it stopped. `scenario` is the one it ran (its
  // scenario(), backend resolved). Errors: InvalidArgument naming the field for a state that
  // does not fit the scenario (sim::Simulation::Restore, sim::StateFromProto), and Create's.
  static absl::StatusOr<std::unique_ptr<RoomSimulation>> Restore(
      const smoke::v1::Scenario& scenario, const smoke::v1::SavedSimulation& saved,
      const RoomSimulationOptions& options);
  // Saving, in two halves so that the owning Room holds its lock only for the first.
  // CaptureState copies the whole simulation state, detector latches included: the particles
  // are read back on the solver thread and copied, the rest is small (errors: the solver's).
  // WriteSavedState converts a capture into `*out` (replaced): a proto field per particle
  // array, about a third of the whole save at 200k particles (bench_soak --main_particles).
  struct SavedCapture {
    sim::SimulationState state;
    std::vector<std::optional<double>> detectors;  // each probe detector's activation time
  };
  absl::StatusOr<SavedCapture> CaptureState() const;
  static void WriteSavedState(const SavedCapture& capture, smoke::v1::SavedSimulation* out);
  ~RoomSimulation();
  // Interior cells of a room's grid (before anything is allocated); meaningful for a finite,
  // positive size and cell size, saturating at 9e18 cells.
  static int64_t CellsOf(const smoke::v1::Room& room);

  // Advances one dt. Errors: the solver's (Unavailable for a lost GPU).
  absl::Status Step();
  // Back to t = 0 of the scenario (a fresh simulation; particle ids restart).
  absl::Status Reset();

  double time_s() const;
  uint64_t tick() const;
  double dt_s() const;
  int nx() const;
  int ny() const;
  int nz() const;
  double cell_size_m() const;
  int64_t particle_budget() const;
  // rho0 in force (lowered where a room full of smoke would not fit the budget) and whether
  // even rho0 = 1 does not fit (sim::Simulation::rho0_lowered, budget_short); fixed at creation.
  double target_particles_per_cell() const;
  bool particle_budget_short() const;
  absl::string_view backend_name() const;
  const smoke::v1::Scenario& scenario() const { return scenario_; }
  // What a client draws (room_geometry.h); fixed for the room's lifetime.
  const smoke::v1::RoomGeometry& geometry() const { return geometry_; }
  // scenario::ScenarioWarnings of the scenario ("field.path: ..."); fixed for its lifetime.
  const std::vector<std::string>& warnings() const { return warnings_; }
  // The room interior, the particle codec's quantisation bounds.
  codec::AxisBox bounds() const;

  // Live controls. NotFound for an unknown fire or opening, InvalidArgument for a bad value,
  // FailedPrecondition for a control that does not fit the fire (an HRR for a bare source, a
  // particle rate for a fire with an HRR curve).
  absl::Status IgniteFire(absl::string_view fire);
  absl::Status ExtinguishFire(absl::string_view fire);
  absl::Status SetFireRate(absl::string_view fire, double particles_per_s);
  absl::Status SetFireHrr(absl::string_view fire, double hrr_kw);
  absl::Status SetOpening(absl::string_view opening, bool open);
  absl::StatusOr<bool> IsOpen(absl::string_view opening) const;

  // Solver read-back (the only access to particles): counts as Solver::ReadDensity.
  absl::Status ReadDensity(std::vector<uint32_t>* counts) const;
  absl::Status ReadParticles(sim::ParticleSet* out) const;
  // The same, with the turbulent kick the particles take (seed, per-axis amplitude as the
  // solvers apply it) and the solver's move counter at the read, for the particle codec.
  absl::Status ReadParticles(sim::ParticleSet* out, codec::ParticleInput::Kick* kick) const;

  // Layer height, probe and fire readings and particle counts at the current instant (reads the
  // solver back through sim::RoomObserver). Overwrites `*out`; `sent` stays 0. The layer height
  // is the soot-based interface (RoomObserver, as FDS's z_soot50) while the room holds soot,
  // else the model's particle-density interface (bare sources carry no soot).
  absl::Status FillMetrics(smoke::v1::FrameMetrics* out);
  // Per interior cell (x fastest): soot density, kg/m^3, and gas temperature, degrees C, as the
  // room observer derives them from the particles at the current instant (reads the solver
  // back; observing an instant again changes no reading).
  absl::Status ReadCellFields(std::vector<float>* soot_kg_m3, std::vector<float>* temperature_c);
  // Only the particle counts (no read-back needed).
  void FillCounts(smoke::v1::ParticleCounts* out) const;

 private:
  RoomSimulation(const smoke::v1::Scenario& scenario, const RoomSimulationOptions& options);
  // Builds the simulation; from `saved` when given.
  absl::Status Build(const smoke::v1::SavedSimulation* saved = nullptr);
  // Runs `call` (returning absl::Status) where the solver may be used: inline for CPU
  // solvers, on the process's one GPU thread for GPU ones (see room_simulation.cc).
  template <typename Call>
  absl::Status OnSolverThread(Call&& call) const;

  smoke::v1::Scenario scenario_;
  RoomSimulationOptions options_;
  std::unique_ptr<sim::Simulation> sim_;
  std::unique_ptr<sim::RoomObserver> observer_;  // over sim_'s cells
  smoke::v1::RoomGeometry geometry_;  // set with sim_
  std::vector<std::string> warnings_;  // set with sim_
  bool gpu_ = false;  // the solver may be a GPU one: solver calls go to the GPU thread
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_ROOM_SIMULATION_H_
