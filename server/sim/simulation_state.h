// SimulationState: everything a running Simulation holds beyond its scenario, as plain data, so
// that a room can be saved and brought back as the same simulation. A Simulation restored from
// the scenario it was created with and a SimulationState it saved (Simulation::SaveState,
// Simulation::Restore) steps on exactly as the saved one would have: the same particles, bit for
// bit, on the same backend.
//
//   absl::StatusOr<SimulationState> state = sim->SaveState();          // at t
//   absl::StatusOr<std::unique_ptr<Simulation>> again =
//       Simulation::Restore(scenario, *state);                          // continues from t
//
// What it holds: the step counter (time), the scenario playback position (next event), the
// emitter (per-fire rates, carries, the id serial), the birth ledger, the soot pool, each
// fire's physics (its HRR curve as a recipe: the base curve and the extinguish / re-ignite
// events applied to it, the curve's origin, the last step's HRR and plume production), the
// openings (open, neutral plane), the smoke-layer interface, the compression flow's potential, and the solver's particles with
// its counters. Derived data (the density grid, tables, the solver's caches) is rebuilt.
//
// Plain value type; no invariants are enforced here: Simulation::Restore checks a state
// against the scenario and rejects what does not fit (InvalidArgument naming the field).
#ifndef SMOKE_SERVER_SIM_SIMULATION_STATE_H_
#define SMOKE_SERVER_SIM_SIMULATION_STATE_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/physics/smoke_source.h"
#include "server/sim/birth_ledger.h"
#include "server/sim/curve_recipe.h"
#include "server/sim/emitter.h"
#include "server/sim/particle_set.h"
#include "server/sim/simulation.h"
#include "server/sim/solver.h"
#include "smoke/v1/scenario.pb.h"
#include "smoke/v1/state.pb.h"

namespace smoke::sim {

struct FireSnapshot {
  std::string name;                 // checked against the scenario's fire at the same index
  CurveRecipe spec_curve;           // physical fires: the curve the next first ignition starts
  std::optional<CurveRecipe> curve;  // physical fires: the curve in force (nullopt: never lit)
  double origin_s = 0.0;            // simulated time of the curve's t = 0
  double hrr_kw = 0.0;              // at the middle of the last step
  double rate_per_s = 0.0;          // the plume's emission of the last step
  physics::SmokeProduction production;
};

struct OpeningSnapshot {
  std::string name;  // checked against the scenario's opening at the same index
  bool open = false;
  double neutral_plane_m = 0.0;  // as last set (side walls; -infinity: open whole)
};

struct SimulationState {
  uint64_t step = 0;
  size_t next_event = 0;
  std::vector<double> interfaces_m;  // per space (Simulation::interface_height_m)
  SootBudget soot;
  std::vector<BirthLedger::Entry> births;
  Emitter::State emitter;
  std::vector<FireSnapshot> fires;        // scenario order
  std::vector<OpeningSnapshot> openings;  // scenario order
  double vent_upper_over_ambient = 1.0;   // Tu / Ta the neutral planes were last set with
  std::vector<double> compression_potential;  // per interior cell; empty: none
  ParticleSet particles;                  // the solver's order
  SolverCounters solver;
};

// The state as its proto (proto/smoke/v1/state.proto) and back. StateFromProto checks only the
// shape (parallel arrays of one length, at most `max_particles` particles, counts in range),
// InvalidArgument naming the field; what the values mean is Simulation::Restore's to check.
void StateToProto(const SimulationState& state, smoke::v1::SavedSimulation* out);
absl::StatusOr<SimulationState> StateFromProto(const smoke::v1::SavedSimulation& proto,
                                               int64_t max_particles);

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_SIMULATION_STATE_H_
