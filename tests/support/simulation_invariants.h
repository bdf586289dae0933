// SimulationInvariants: what must hold at every instant of any simulation a validated scenario
// describes, checked against a sim::Simulation. Shared by the stability tests
// (tests/sim/stability_test.cc), the randomised stress suite (tests/stress/) and the scenario
// fuzzer (tests/fuzz/scenario_fuzzer.cc), so that all three hold the simulation to one list:
//   * every particle is finite, inside the room, in a free cell, with heat in [0, 1];
//   * emitted == alive + exited exactly, no counter negative, alive <= the particle budget, and
//     the solver's particles are as many as alive says;
//   * the density grid counts exactly the particles alive, none in a solid cell;
//   * soot produced == in room + exited (relative kSootRelativeTolerance), all finite and >= 0;
//     every fire's HRR, emission and temperature rise finite and >= 0;
//   * RoomObserver's layer heights lie in [0, H], its temperatures are finite and not below
//     ambient, its profile is finite, every probe's visibility lies in (0, kMaxVisibilityM].
//
//   SimulationInvariants invariants(scenario, *sim);
//   absl::Status st = invariants.StepAndCheck(*sim, 100);  // FailedPrecondition naming the rule
//
// Errors: FailedPrecondition whose message names the broken invariant with its values and ends
// with the time and step ("... (t = 1.25 s, step 25)"); a failed Step or read-back is returned
// with the same suffix. No gtest dependency (the fuzzers use it too): tests wrap the result in
// IsOk() (tests/support/status_matchers.h).
//
// Ownership: keeps a RoomObserver (built from the scenario's probes and the simulation's cell
// map, which must outlive it) and scratch buffers. Not thread-safe; one simulation per object.
#ifndef SMOKE_TESTS_SUPPORT_SIMULATION_INVARIANTS_H_
#define SMOKE_TESTS_SUPPORT_SIMULATION_INVARIANTS_H_

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "server/sim/cell_map.h"
#include "server/sim/particle_set.h"
#include "server/sim/room_observer.h"
#include "server/sim/simulation.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::testing {

class SimulationInvariants {
 public:
  static constexpr double kSootRelativeTolerance = 1e-9;
  static constexpr double kMaxVisibilityM = 30.0;

  SimulationInvariants(const smoke::v1::Scenario& scenario, const sim::Simulation& sim)
      : observer_(scenario.probes(), sim.cells()) {}

  // Every invariant of the file comment at the simulation's current instant.
  absl::Status Check(const sim::Simulation& sim) {
    absl::Status st = CheckParticlesAndCounters(sim);
    if (st.ok()) st = CheckDensity(sim);
    if (st.ok()) st = CheckSoot(sim);
    if (st.ok()) st = CheckObservation(sim);
    return st;
  }

  // Steps `steps` times, checking after every `every`-th step and after the last one.
  absl::Status StepAndCheck(sim::Simulation& sim, int steps, int every = 1) {
    for (int n = 1; n <= steps; ++n) {
      if (absl::Status st = sim.Step(); !st.ok()) {
        return absl::Status(st.code(), absl::StrCat("Step failed: ", st.message(), When(sim)));
      }
      if (n % every != 0 && n != steps) continue;
      if (absl::Status st = Check(sim); !st.ok()) {
        return absl::Status(st.code(), absl::StrCat(st.message(), When(sim)));
      }
    }
    return absl::OkStatus();
  }

  // The most particles alive at any check so far.
  int64_t max_alive() const { return max_alive_; }

 private:
  template <typename... Parts>
  static absl::Status Broken(const Parts&... parts) {
    return absl::FailedPreconditionError(absl::StrCat(parts...));
  }
  static std::string When(const sim::Simulation& sim) {
    return absl::StrCat(" (t = ", sim.time_s(), " s, step ", sim.step_index(), ")");
  }
  static bool Finite(double v) { return std::isfinite(v); }
  // Every digit a float has: a particle a hair over a cell boundary must read as such.
  static std::string Exact(float v) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.9g", static_cast<double>(v));
    return text;
  }

  absl::Status CheckParticlesAndCounters(const sim::Simulation& sim) {
    const sim::SimCounters c = sim.counters();
    if (c.emitted != c.alive + c.exited) {
      return Broken("emitted ", c.emitted, " != alive ", c.alive, " + exited ", c.exited);
    }
    if (c.alive < 0 || c.exited < 0 || c.refused < 0) {
      return Broken("negative counter: alive ", c.alive, ", exited ", c.exited, ", refused ",
                    c.refused);
    }
    if (c.alive > sim.params().particle_budget) {
      return Broken("alive ", c.alive, " over the budget ", sim.params().particle_budget);
    }
    max_alive_ = std::max(max_alive_, c.alive);
    if (absl::Status st = sim.solver().ReadParticles(&particles_); !st.ok()) {
      return absl::Status(st.code(), absl::StrCat("ReadParticles: ", st.message()));
    }
    if (static_cast<int64_t>(particles_.size()) != c.alive) {
      return Broken(particles_.size(), " particles read, alive() says ", c.alive);
    }
    const sim::CellMap& cells = sim.cells();
    // The grid's extent n * h, in double: the float product can round below a position that
    // CellOf (floor(p / h), the model's one cell lookup) still puts in the last cell.
    const double h = static_cast<double>(cells.cell_size_m());
    const double extent[3] = {h * cells.nx(), h * cells.ny(), h * cells.nz()};
    for (size_t p = 0; p < particles_.size(); ++p) {
      const float pos[3] = {particles_.x[p], particles_.y[p], particles_.z[p]};
      const float heat = particles_.heat[p];
      auto where = [&] {
        return absl::StrCat("particle ", p, " (id ", particles_.id[p], ") at (", Exact(pos[0]),
                            ", ", Exact(pos[1]), ", ", Exact(pos[2]), ") in cell (",
                            cells.CellOf(pos[0], pos[1], pos[2]).i, ", ",
                            cells.CellOf(pos[0], pos[1], pos[2]).j, ", ",
                            cells.CellOf(pos[0], pos[1], pos[2]).k, "), heat ", Exact(heat));
      };
      for (int axis = 0; axis < 3; ++axis) {
        const double v = static_cast<double>(pos[axis]);
        if (!std::isfinite(v) || v < 0.0 || v >= extent[axis]) {
          return Broken(where(), ": outside the room [0, ", extent[0], ") x [0, ", extent[1],
                        ") x [0, ", extent[2], ")");
        }
      }
      const sim::CellType type = cells.TypeAt(pos[0], pos[1], pos[2]);
      if (type != sim::CellType::kFree) {
        return Broken(where(), ": not in a free cell (type ", static_cast<int>(type), ")");
      }
      if (!(heat >= 0.0f && heat <= 1.0f)) return Broken(where(), ": heat outside [0, 1]");
    }
    return absl::OkStatus();
  }

  // The grid and the particles describe the same instant (solver.h), so the grid holds exactly
  // the particles alive, and a solid cell never counts one.
  absl::Status CheckDensity(const sim::Simulation& sim) {
    if (absl::Status st = sim.solver().ReadDensity(&counts_); !st.ok()) {
      return absl::Status(st.code(), absl::StrCat("ReadDensity: ", st.message()));
    }
    const sim::CellMap& cells = sim.cells();
    const int nx = cells.nx();
    const int ny = cells.ny();
    const int nz = cells.nz();
    const size_t expected = static_cast<size_t>(nx) * static_cast<size_t>(ny) *
                            static_cast<size_t>(nz);
    if (counts_.size() != expected) {
      return Broken("ReadDensity gave ", counts_.size(), " cells, the grid has ", expected);
    }
    const int64_t alive = sim.counters().alive;
    int64_t total = 0;
    size_t index = 0;
    for (int k = 0; k < nz; ++k) {
      for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i, ++index) {
          const uint32_t count = counts_[index];
          total += count;
          if (count > 0 && cells.Type(cells.Index(i, j, k)) != sim::CellType::kFree) {
            return Broken("cell (", i, ", ", j, ", ", k, ") is not free (type ",
                          static_cast<int>(cells.Type(cells.Index(i, j, k))), ") yet holds ",
                          count, " particles");
          }
          if (static_cast<int64_t>(count) > alive) {
            return Broken("cell (", i, ", ", j, ", ", k, ") holds ", count, " particles of ",
                          alive, " alive");
          }
        }
      }
    }
    if (total != alive) {
      return Broken("the density grid counts ", total, " particles, ", alive, " alive");
    }
    return absl::OkStatus();
  }

  static absl::Status CheckSoot(const sim::Simulation& sim) {
    const sim::SootBudget& soot = sim.soot();
    if (!(Finite(soot.produced_kg) && Finite(soot.in_room_kg) && Finite(soot.exited_kg) &&
          soot.produced_kg >= 0.0 && soot.in_room_kg >= 0.0 && soot.exited_kg >= 0.0)) {
      return Broken("soot budget not finite and >= 0: produced ", soot.produced_kg, ", in room ",
                    soot.in_room_kg, ", exited ", soot.exited_kg);
    }
    const double gap = std::fabs(soot.produced_kg - (soot.in_room_kg + soot.exited_kg));
    if (gap > kSootRelativeTolerance * soot.produced_kg) {
      return Broken("soot not conserved: produced ", soot.produced_kg, " kg, in room ",
                    soot.in_room_kg, " + exited ", soot.exited_kg, " (gap ", gap, " kg)");
    }
    const double per_particle = sim.soot_per_particle_kg();
    if (!(Finite(per_particle) && per_particle >= 0.0)) {
      return Broken("soot per particle ", per_particle);
    }
    for (const sim::FireReading& fire : sim.fires()) {
      if (!(Finite(fire.hrr_kw) && fire.hrr_kw >= 0.0 && Finite(fire.emission_particles_per_s) &&
            fire.emission_particles_per_s >= 0.0 &&
            Finite(fire.production.temperature_rise_k))) {
        return Broken("fire ", fire.name, ": hrr ", fire.hrr_kw, " kW, emission ",
                      fire.emission_particles_per_s, " /s, rise ",
                      fire.production.temperature_rise_k, " K");
      }
    }
    return absl::OkStatus();
  }

  absl::Status CheckObservation(const sim::Simulation& sim) {
    absl::StatusOr<sim::RoomObservation> seen = observer_.Observe(sim);
    if (!seen.ok()) {
      return absl::Status(seen.status().code(),
                          absl::StrCat("Observe: ", seen.status().message()));
    }
    const double room_h =
        static_cast<double>(sim.cells().cell_size_m()) * static_cast<double>(sim.cells().ny());
    const double slack = 1e-6;
    for (double layer : {seen->layer_height_m, seen->layer_height_thermal_m}) {
      if (!(Finite(layer) && layer >= -slack && layer <= room_h + slack)) {
        return Broken("layer height ", seen->layer_height_m, " m (thermal ",
                      seen->layer_height_thermal_m, " m) outside [0, ", room_h, "]");
      }
    }
    auto warm = [&](double t_c) {
      return Finite(t_c) && t_c >= sim::kAmbientTemperatureC - slack;
    };
    if (!warm(seen->upper_temperature_c) || !warm(seen->lower_temperature_c)) {
      return Broken("upper ", seen->upper_temperature_c, " C, lower ",
                    seen->lower_temperature_c, " C");
    }
    for (const sim::ProfileLayer& layer : seen->profile) {
      if (!warm(layer.temperature_c) || !Finite(layer.soot_kg_m3) || layer.soot_kg_m3 < 0.0 ||
          !Finite(layer.particles_per_cell)) {
        return Broken("profile layer at ", layer.y_m, " m: ", layer.temperature_c, " C, ",
                      layer.soot_kg_m3, " kg/m3, ", layer.particles_per_cell, " per cell");
      }
    }
    for (const sim::ProbeObservation& probe : seen->probes) {
      if (!(probe.visibility_m > 0.0 && probe.visibility_m <= kMaxVisibilityM) ||
          !warm(probe.temperature_c) || !Finite(probe.soot_kg_m3) || probe.soot_kg_m3 < 0.0) {
        return Broken("probe ", probe.name, ": visibility ", probe.visibility_m, " m, ",
                      probe.temperature_c, " C, soot ", probe.soot_kg_m3, " kg/m3");
      }
    }
    return absl::OkStatus();
  }

  sim::RoomObserver observer_;
  sim::ParticleSet particles_;
  std::vector<uint32_t> counts_;
  int64_t max_alive_ = 0;
};

}  // namespace smoke::testing

#endif  // SMOKE_TESTS_SUPPORT_SIMULATION_INVARIANTS_H_
