// Simulation: one room's smoke, stepped on simulated time. Owns the cell map, the emitter and a
// solver backend, drives the fires' physics, plays the scenario's timed events, and offers the
// live controls the server and the scenario scripts use (fires, openings).
//
//   absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(scenario);
//   while ((*sim)->time_s() < 60.0) RETURN_IF_ERROR((*sim)->Step());
//
// Step order: events due by the start of the step are applied (in file order); each physical
// fire's HRR at the middle of the step sets, through its plume (physics/smoke_source.h), how
// many particles it emits (volume flow * rho0 / h^3), the temperature they are born with and
// the soot it adds; the solver steps; time advances by dt. Every few steps (kInterfaceEvery_s)
// the smoke-layer interface the plumes entrain up to is re-read from the density grid. A room
// with no particles and no burning fire skips the solver entirely.
//
// The interface the plumes entrain up to is the smoke's own extent, the model's layer height at
// half the target density (vertical_profile.h): a particle stands for h^3 / rho0 of smoke, so
// above it the cells are at least half full. Only a layer hanging from the ceiling counts (its
// top row, or the row under a thin ceiling row, at that density): smoke pooled round a burner
// before a layer forms is not an interface. (The reported, FDS-comparable interface is the
// soot half-max height of RoomObserver.)
//
// Openings in side walls carry a two-way flow: at each re-read the neutral plane of each one
// is set from the smoke's temperature (the hottest plume's delivered temperature; ambient
// without a fire) as for a well-mixed hot room, (head - N) / (N - sill) = (Tu / Ta)^(1/3); smoke
// leaves above it, and below it the opening reads as wall, where cool air comes in
// (CellMap::SetNeutralPlane). Once the layer reaches an opening, the fires' smoke is at least
// the layer's steady vent throughput (physics::LayerVentThroughput: what the plumes do not
// deliver is air mixed in across the interface), and the room drains towards the openings'
// open parts as a potential flow carrying that flux (CellMap::SetVentFlux).
//
// A building (several spaces, CellMap) keeps an interface per space, read from that space's
// own cells; a fire's plume entrains up to its space's interface, its births and ceiling jet
// lie under its space's ceiling, and its vent throughput is that of its space's openings: those
// to the outside and the internal ones, through which its layer spills into the next space as
// through a door to the outside. The vent flow (one potential flow over every free cell
// connected to an opening to the outside) carries that flux; a building with no opening to the
// outside has none, and smoke crosses its internal openings by the model's own spreading and
// the compression flow alone.
//
// Soot: the room's soot is one well-mixed pool shared equally by its particles (the plume
// stirs the layer it rises into, as a two-zone model assumes), so a cell holds
// count * soot_per_particle_kg() of it. The bookkeeping is exact: soot produced = soot in the
// room + soot that left, where each particle that leaves takes its share. Soot produced while
// no particle is alive waits in the pool for the next ones.
//
// Not thread-safe: one owner at a time (the server gives each room one).
#ifndef SMOKE_SERVER_SIM_SIMULATION_H_
#define SMOKE_SERVER_SIM_SIMULATION_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "server/physics/fire_spec.h"
#include "server/physics/smoke_source.h"
#include "server/physics/vent_flow.h"
#include "server/sim/birth_ledger.h"
#include "server/sim/cell_map.h"
#include "server/sim/compression_flow.h"
#include "server/sim/curve_recipe.h"
#include "server/sim/emitter.h"
#include "server/sim/model_params.h"
#include "server/sim/solver.h"
#include "server/sim/space_surface.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::sim {

struct SimulationState;  // simulation_state.h

struct SimCounters {
  int64_t emitted = 0;
  int64_t alive = 0;
  int64_t exited = 0;
  int64_t refused = 0;  // not emitted because the room was at its particle budget
};

struct SootBudget {
  double produced_kg = 0.0;  // by every fire since the start
  double in_room_kg = 0.0;   // carried by the particles alive (or waiting for some)
  double exited_kg = 0.0;    // taken out through openings by the particles that left
};

// One fire at the current instant.
struct FireReading {
  std::string name;
  bool physical = false;  // has an HRR curve (else a bare model source)
  bool burning = false;
  double hrr_kw = 0.0;     // 0 for a bare source
  double emission_particles_per_s = 0.0;
  physics::SmokeProduction production;  // the last step's (zeros for a bare source)
};

// The smoke-layer interface the plumes entrain up to is re-read this often (simulated seconds).
inline constexpr double kInterfaceEvery_s = 0.5;
// Birth-ledger entries of particles that are all gone are dropped this often (simulated seconds)
// once the ledger holds more than kLedgerPruneEntries (one particle read-back each time).
inline constexpr double kLedgerPruneEvery_s = 30.0;
inline constexpr size_t kLedgerPruneEntries = 256;

class Simulation {
 public:
  // `scenario` must have passed scenario::ValidateScenario; Create re-checks what it relies on
  // (InvalidArgument) and fails with Unavailable when the requested backend cannot run here.
  // The solver comes from options.factory (default: CreateSolver, the CPU backends).
  static absl::StatusOr<std::unique_ptr<Simulation>> Create(const smoke::v1::Scenario& scenario,
                                                            const SolverOptions& options = {});

  // Saving and restoring a room (simulation_state.h). SaveState copies the whole state (reads
  // the particles back: errors are the solver's). Restore creates the simulation of `scenario`
  // (errors as Create) and puts `state` back into it: `scenario` must be the one the state was
  // saved from; InvalidArgument, naming the field, for a state that does not fit it (other
  // fires, openings or particle budget, an event index past the end, particles outside free
  // cells, a curve recipe that does not build).
  absl::StatusOr<SimulationState> SaveState() const;
  static absl::StatusOr<std::unique_ptr<Simulation>> Restore(const smoke::v1::Scenario& scenario,
                                                             const SimulationState& state,
                                                             const SolverOptions& options = {});

  // Advances one dt. Errors: those of the events being applied (the scenario was validated, so
  // only a solver failure in practice) and of Solver::Step.
  absl::Status Step();
  // Steps until time_s() >= t_s.
  absl::Status RunUntil(double t_s);

  double time_s() const { return static_cast<double>(step_) * params_.dt_s; }
  uint64_t step_index() const { return step_; }
  SimCounters counters() const;
  const SootBudget& soot() const { return soot_; }
  // The soot each living particle carries (kg); 0 with no particles.
  double soot_per_particle_kg() const;
  // The interface the plumes of a space's fires currently entrain up to (m above the room's
  // floor, y), as of the last re-read; the space's ceiling before there is a layer there, and in
  // a space without a fire.
  double interface_height_m(int space = 0) const {
    return interfaces_m_[static_cast<size_t>(space)];
  }
  // Temperature rise (K) each particle was born with, in quarter kelvins, by id (see
  // birth_ledger.h). Entries older than the oldest particle alive are dropped every
  // kLedgerPruneEvery_s once there are more than kLedgerPruneEntries.
  const BirthLedger& births() const { return ledger_; }
  int64_t next_serial() const { return emitter_->emitted(); }
  std::vector<FireReading> fires() const;

  const CellMap& cells() const { return *cells_; }
  // The particle budget and rho0: a particle stands for h^3 / rho0 of smoky gas, so the room's
  // free volume full of smoke takes rho0 x its free cells. Where that exceeds the budget, rho0
  // is lowered to budget / free cells at creation (each particle then stands for more gas; not
  // below 1) and params() carries the lowered value; scenario_rho0() is the one asked for.
  // budget_short() is true when even rho0 = 1 does not fit: emission will be refused before
  // the room is full, and every report says so.
  double scenario_rho0() const { return scenario_rho0_; }
  bool rho0_lowered() const { return params_.target_particles_per_cell < scenario_rho0_; }
  bool budget_short() const { return budget_short_; }
  // Conjugate-gradient iterations of the last compression-flow solve (0 with the flow off).
  int compression_iterations() const { return compression_iterations_; }
  const ModelParams& params() const { return params_; }
  const Solver& solver() const { return *solver_; }
  Solver& solver() { return *solver_; }

  // Live controls, effective from the current time; NotFound for unknown names,
  // InvalidArgument for bad values, FailedPrecondition for a control that does not fit the fire
  // (an HRR for a bare source, a particle rate for a physical fire). Igniting a burning fire or
  // extinguishing an extinguished one changes nothing. A re-ignited physical fire restarts its
  // curve; an extinguished one decays over `decay_s` (default: the fire's extinguish_decay_s).
  absl::Status IgniteFire(absl::string_view fire);
  absl::Status ExtinguishFire(absl::string_view fire, std::optional<double> decay_s = {});
  absl::Status SetFireHrr(absl::string_view fire, double hrr_kw);
  absl::Status SetFireRate(absl::string_view fire, double particles_per_s);
  // Closing an internal opening moves the particles in its cells (now wall) into the nearest
  // free cell of a space beside it, so that every particle stays in a free cell.
  absl::Status SetOpening(absl::string_view opening, bool open);

 private:
  // A fire's physics state; bare sources have no spec.
  struct FireState {
    std::string name;
    double base_y_m = 0.0;
    double x_m = 0.0, z_m = 0.0;  // burner centre
    int space = 0;                 // the space it burns in (CellMap::spaces())
    std::optional<physics::FireSpec> spec;
    // The curve in force, in its own time (t - origin_s); nullopt until first ignited.
    std::optional<physics::HrrCurve> curve;
    double origin_s = 0.0;
    double hrr_kw = 0.0;  // at the middle of the last step
    double rate_per_s = 0.0;
    // Whether its plume reaches the ceiling (PlumeReachesCeiling): the room's interior cells
    // never change type, so this is set once, at creation.
    bool plume_reaches_ceiling = false;
    physics::SmokeProduction production;
    // How spec->curve and curve were built, so that a save can build them again.
    CurveRecipe spec_recipe;
    std::optional<CurveRecipe> curve_recipe;  // set with curve
  };

  Simulation() = default;
  absl::Status ApplyEvent(const smoke::v1::Event& event);
  absl::StatusOr<FireState*> FindPhysical(absl::string_view fire, absl::string_view control);
  // Sets every physical fire's emission for the step that starts now; returns the soot made.
  double DriveFires();
  // Where a plume-driven fire's births go (Emitter::SetSource): the top cell layer, and the
  // plume's share in the column below it; on the burner when a solid cell stands over it.
  BirthSpread PlumeBirths(const FireState& fire) const;
  // The steady throughput of a space's layer through its open side-wall openings to the outside
  // and its open internal openings at its current interface, heated by `convective_kw`
  // (physics::LayerVentThroughput).
  physics::VentThroughput VentThroughput(int space, double convective_kw) const;
  // The convective heat (kW) of each space's fires, from their last production (0 for a bare
  // source).
  std::vector<double> ConvectiveKwBySpace() const;
  // The height of a space's ceiling (its top cell layer's top, m).
  double CeilingM(int space) const;
  // The bottom of the burner's cell layer (m), as the emitter places births from it.
  double BurnerCellM(const FireState& fire) const;
  // The model's interface in a space from counts_ (the density just re-read): see
  // RefreshInterface.
  double SpaceInterfaceM(int space) const;
  // What the vent flow drains (CellMap::SetVentFlux): the throughputs of the spaces for their
  // fires' last convective heat, summed, in steps of 1/16 octave.
  double VentFluxM3PerS() const;
  // Whether every cell from the burner up to the ceiling above the burner's centre is free, so
  // that the plume reaches the ceiling there (FireState::plume_reaches_ceiling caches it).
  bool PlumeReachesCeiling(const FireState& fire) const;
  // The ceiling jets of the burning fires whose plume reaches the ceiling, from their HRR
  // (CellMap::SetCeilingJets); after DriveFires and on restore.
  void SetCeilingJets();
  absl::Status RefreshInterface();

  // Solves the compression flow for counts_ (the density just re-read) and sets it on the cell
  // map; clears it when no particle is alive. No-op with the flow off.
  void UpdateCompressionFlow(bool any_particles);
  // Lowers rho0 where the room full of smoke would not fit in the particle budget (Create).
  void FitDensityToBudget();
  // Sets the cell map's compression flow from compression_'s potential.
  void ApplyCompressionFlow();
  // Sets the vent flow from the fires' last production: its source spaces (those with a fire
  // giving off heat) and its flux (VentFluxM3PerS).
  void SetVentFlow();
  // Splits every open side-wall opening into outflow above its neutral plane and inflow below.
  void SetNeutralPlanes();
  // Moves the particles that lie in a solid cell of internal opening `index` (just closed) along
  // one axis into the nearest free cell of a space (SetOpening).
  absl::Status EvacuateOpening(size_t index);
  // Drops the birth-ledger entries older than the oldest particle alive.
  absl::Status PruneBirths();

  ModelParams params_;
  std::unique_ptr<CellMap> cells_;  // heap-held: the solver and emitter keep references
  std::unique_ptr<Emitter> emitter_;
  std::unique_ptr<Solver> solver_;
  std::vector<FireState> fires_;  // scenario order, as the emitter's sources
  std::vector<smoke::v1::Event> events_;
  size_t next_event_ = 0;
  uint64_t step_ = 0;
  uint64_t interface_every_steps_ = 1;
  uint64_t prune_every_steps_ = 1;
  std::vector<double> interfaces_m_;  // per space (CellMap::spaces())
  std::vector<SpaceSurface> surfaces_;  // per space: what its layer loses heat to
  SootBudget soot_;
  BirthLedger ledger_;
  EmissionPlan births_;  // the step's plan, reused
  std::vector<uint32_t> counts_;  // RefreshInterface's scratch
  std::vector<double> neutral_planes_m_;  // per opening, as last set (saved with the state)
  std::vector<CellMap::CeilingJetSource> jet_sources_;  // scratch for SetCeilingJets
  double scenario_rho0_ = 0.0;
  bool budget_short_ = false;
  std::unique_ptr<CompressionFlow> compression_;  // null with the flow off
  std::vector<float> compression_velocity_;       // scratch for ApplyCompressionFlow
  int compression_iterations_ = 0;                // of the last solve
  double vent_upper_over_ambient_ = 1.0;   // Tu / Ta the neutral planes were last set with (saved)
  ParticleSet alive_;             // PruneBirths' scratch
};

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_SIMULATION_H_
