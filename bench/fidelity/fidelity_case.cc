#include "bench/fidelity/fidelity_case.h"

#include <chrono>
#include <cmath>
#include <algorithm>
#include <cstdint>
#include <memory>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "server/backends/backend_factory.h"
#include "server/scenario/scenario_validator.h"
#include "server/sim/room_observer.h"
#include "server/sim/simulation.h"

namespace smoke::bench {
namespace {

double VisibilityTime(const std::vector<FidelitySample>& samples, int probe) {
  Series s;
  for (const FidelitySample& x : samples) {
    s.t_s.push_back(x.t_s);
    s.value.push_back(x.visibility_m[probe]);
  }
  return s.FirstBelowFor(kVisibilityLimitM, kVisibilityHoldS);
}

// The deepest temperature inversion in the layer (cell layers above `interface_m`): the largest
// m such that a cell layer is more than kInversionK warmer than the one m layers above it.
int InversionCells(const std::vector<sim::ProfileLayer>& profile, double interface_m) {
  int deepest = 0;
  for (size_t j = 0; j < profile.size(); ++j) {
    if (profile[j].y_m < interface_m) continue;
    for (size_t k = j + 1; k < profile.size(); ++k) {
      if (profile[j].temperature_c > profile[k].temperature_c + kInversionK) {
        deepest = std::max(deepest, static_cast<int>(k - j));
      }
    }
  }
  return deepest;
}

}  // namespace

std::vector<std::string> ScoredDevices(const smoke::v1::Scenario& scenario) {
  std::vector<std::string> devices;
  for (const smoke::v1::Probe& probe : scenario.probes()) {
    if (devices.size() < 2 && absl::StartsWith(probe.name(), kProbePrefix)) {
      devices.push_back(probe.name().substr(kProbePrefix.size()));
    }
  }
  return devices;
}

absl::StatusOr<FidelityResult> RunFidelityCase(const smoke::v1::Scenario& scenario,
                                               const FdsReference& fds,
                                               const FidelityOptions& options) {
  if (absl::Status st = scenario::ValidateScenario(scenario); !st.ok()) return st;
  int probe_index[2] = {-1, -1};
  for (int p = 0, found = 0; p < scenario.probes_size() && found < 2; ++p) {
    if (absl::StartsWith(scenario.probes(p).name(), kProbePrefix)) probe_index[found++] = p;
  }
  if (probe_index[0] < 0 || probe_index[1] < 0) {
    return absl::FailedPreconditionError(
        "the scenario needs two probes named head_<device> (the FDS visibility devices)");
  }
  sim::SolverOptions solver_options(options.threads);
  solver_options.factory = backends::AnySolverFactory();
  absl::StatusOr<std::unique_ptr<sim::Simulation>> sim =
      sim::Simulation::Create(scenario, solver_options);
  if (!sim.ok()) return sim.status();
  sim::RoomObserver observer(scenario.probes(), (*sim)->cells());
  // A building: each FDS space against our space of that name; the temperatures are read in
  // the space of the first scored probe.
  const sim::CellMap& cells = (*sim)->cells();
  std::vector<int> space_of_reference;
  for (const SpaceSeries& space : fds.spaces) {
    int found = -1;
    for (size_t s = 0; s < cells.spaces().size(); ++s) {
      if (cells.spaces()[s].name == space.name) found = static_cast<int>(s);
    }
    if (found < 0) {
      return absl::FailedPreconditionError(absl::StrCat(
          "the FDS case has a space \"", space.name, "\" that the scenario lacks"));
    }
    space_of_reference.push_back(found);
  }
  const smoke::v1::Vec3& first_probe = scenario.probes(probe_index[0]).position_m();
  const int probe_space = std::max(0, cells.SpaceAt(static_cast<float>(first_probe.x()),
                                                    static_cast<float>(first_probe.y()),
                                                    static_cast<float>(first_probe.z())));

  FidelityResult result;
  result.backend = (*sim)->solver().name().data();
  result.room_height_m = (*sim)->cells().ny() * static_cast<double>((*sim)->cells().cell_size_m());
  const size_t x = static_cast<size_t>((*sim)->cells().nx());
  const size_t z = static_cast<size_t>((*sim)->cells().nz());
  result.room_volume_m3 = result.room_height_m * static_cast<double>(x * z) *
                          std::pow(static_cast<double>((*sim)->cells().cell_size_m()), 2.0);
  const int64_t free_cells = cells.FreeCells();
  double particle_steps = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (double t = 0.0;; t += options.sample_every_s) {
    const uint64_t step_before = (*sim)->step_index();
    const int64_t alive_before = (*sim)->counters().alive;
    if (absl::Status st = (*sim)->RunUntil(t); !st.ok()) return st;
    const double steps = static_cast<double>((*sim)->step_index() - step_before);
    particle_steps += steps * 0.5 * static_cast<double>(alive_before + (*sim)->counters().alive);
    result.compression_iterations_max =
        std::max(result.compression_iterations_max, (*sim)->compression_iterations());
    absl::StatusOr<sim::RoomObservation> seen = observer.Observe(**sim);
    if (!seen.ok()) return seen.status();
    FidelitySample s;
    s.t_s = seen->time_s;
    const bool building = !fds.spaces.empty();
    const sim::SpaceObservation* zone =
        building ? &seen->spaces[static_cast<size_t>(probe_space)] : nullptr;
    s.layer_m = building ? seen->spaces[static_cast<size_t>(space_of_reference[0])].layer_height_m
                         : seen->layer_height_m;
    s.thermal_m = building ? zone->layer_height_thermal_m : seen->layer_height_thermal_m;
    s.upper_c = building ? zone->upper_temperature_c : seen->upper_temperature_c;
    for (const int space : space_of_reference) {
      s.space_layer_m.push_back(seen->spaces[static_cast<size_t>(space)].layer_height_m);
    }
    for (int i = 0; i < 2; ++i) {
      const sim::ProbeObservation& probe = seen->probes[static_cast<size_t>(probe_index[i])];
      s.visibility_m[i] = probe.visibility_m;
      s.soot_head_kg_m3[i] = probe.soot_kg_m3;
    }
    s.soot_in_room_kg = seen->soot.in_room_kg;
    s.particles = seen->counters.alive;
    s.inversion_cells = building ? InversionCells(zone->profile, zone->layer_height_m)
                                 : InversionCells(seen->profile, seen->layer_height_m);
    result.samples.push_back(s);
    if (t + 0.5 * options.sample_every_s > options.duration_s) break;
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.speed = result.samples.back().t_s / result.wall_s;
  result.cell_steps_per_s = static_cast<double>(free_cells) *
                            static_cast<double>((*sim)->step_index()) / result.wall_s;
  result.particle_steps_per_s = particle_steps / result.wall_s;

  double layer_sq = 0.0, thermal_sq = 0.0;
  int n = 0;
  for (const FidelitySample& s : result.samples) {
    if (s.t_s < 1.0) continue;
    if (fds.spaces.empty()) {
      layer_sq += std::pow(s.layer_m - fds.soot50_m.At(s.t_s), 2.0);
    } else {  // the RMS over the spaces
      for (size_t k = 0; k < fds.spaces.size(); ++k) {
        layer_sq += std::pow(s.space_layer_m[k] - fds.spaces[k].soot50_m.At(s.t_s), 2.0) /
                    static_cast<double>(fds.spaces.size());
      }
    }
    thermal_sq += std::pow(s.thermal_m - fds.zint_locmean_m.At(s.t_s), 2.0);
    ++n;
  }
  result.layer_rmse_m = n > 0 ? std::sqrt(layer_sq / n) : 0.0;
  result.thermal_rmse_m = n > 0 ? std::sqrt(thermal_sq / n) : 0.0;
  for (int i = 0; i < 2; ++i) {
    result.ours_vis10_s[i] = VisibilityTime(result.samples, i);
    result.fds_vis10_s[i] = fds.visibility_m[i].FirstBelowFor(kVisibilityLimitM, kVisibilityHoldS);
  }
  double ours_rise = 0.0, fds_rise = 0.0;
  int rise_n = 0;
  for (const FidelitySample& s : result.samples) {
    if (s.t_s < kTemperatureFromS) continue;
    ours_rise += s.upper_c - kAmbientC;
    fds_rise += fds.upper_c.At(s.t_s) - kAmbientC;
    ++rise_n;
  }
  result.ours_rise_k = rise_n > 0 ? ours_rise / rise_n : 0.0;
  int deeper = 0;
  for (const FidelitySample& s : result.samples) {
    if (s.t_s < kTemperatureFromS) continue;
    result.inversion_cells = std::max(result.inversion_cells, s.inversion_cells);
    deeper += s.inversion_cells > 1 ? 1 : 0;
  }
  result.inversion_share = rise_n > 0 ? static_cast<double>(deeper) / rise_n : 0.0;
  result.fds_rise_k = rise_n > 0 ? fds_rise / rise_n : 0.0;
  const FidelitySample& last = result.samples.back();
  result.ours_end_soot_kg_m3 = 0.5 * (last.soot_head_kg_m3[0] + last.soot_head_kg_m3[1]);
  result.fds_end_soot_kg_m3 =
      0.5 * (fds.soot_head_kg_m3[0].At(last.t_s) + fds.soot_head_kg_m3[1].At(last.t_s));
  return result;
}

}  // namespace smoke::bench
