#include "server/sim/room_observer.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "server/physics/tenability.h"
#include "server/physics/two_zone.h"
#include "server/sim/space_surface.h"
#include "server/sim/vertical_profile.h"

namespace smoke::sim {
namespace {

// Index of interior cell (i, j, k) in Solver::ReadDensity's order: x fastest, then y, then z.
size_t InteriorIndex(const CellMap& cells, int i, int j, int k) {
  return (static_cast<size_t>(k) * static_cast<size_t>(cells.ny()) + static_cast<size_t>(j)) *
             static_cast<size_t>(cells.nx()) +
         static_cast<size_t>(i);
}

}  // namespace

double ParticleAirMass(double birth_rise_k) {
  const double ambient_k = kAmbientTemperatureC + 273.15;
  return ambient_k / (ambient_k + std::max(birth_rise_k, 0.0));
}

double MixedRiseK(double mass_rise_sum, double mass_sum, double count, double rho0) {
  const double mass = mass_sum + std::max(0.0, rho0 - count);
  return mass > 0.0 ? mass_rise_sum / mass : 0.0;
}

RoomObserver::RoomObserver(const google::protobuf::RepeatedPtrField<smoke::v1::Probe>& probes,
                           const CellMap& cells)
    : cells_(cells), opening_flows_(cells) {
  const double h = cells.cell_size_m();
  for (const smoke::v1::Probe& p : probes) {
    // Cell-layer centres are at (j + 1/2) h; clamped to the room's rows.
    const double row = std::clamp(p.position_m().y() / h - 0.5, 0.0, cells.ny() - 1.0);
    const int below = static_cast<int>(std::floor(row));
    const auto x = static_cast<float>(p.position_m().x());
    const auto y = static_cast<float>(p.position_m().y());
    const auto z = static_cast<float>(p.position_m().z());
    probes_.push_back(Probe{
        p.name(),
        cells.CellOf(x, y, z),
        cells.SpaceAt(x, y, z),
        below,
        std::min(below + 1, cells.ny() - 1),
        row - below,
        p.has_visibility_factor() ? p.visibility_factor()
                                  : physics::VisibilityFactor(physics::SignKind::kLightReflecting),
        p.has_detector_obscuration_percent_per_m() ? p.detector_obscuration_percent_per_m()
                                                   : physics::kUl268ObscurationPercentPerM,
        std::nullopt});
  }
}

namespace {

// Horizontal sums over the free cells of each cell layer of one space (-1: every free cell).
struct LayerSums {
  int j_min = 0;
  std::vector<double> count, rise;
  std::vector<int64_t> free_cells;
};

// The layer interfaces and temperatures of a profile read over `sums`, its layers from
// sums.j_min up; heights in the room frame.
void ReadZones(const LayerSums& sums, double h, double soot_per_count, SpaceObservation* out) {
  const size_t n = sums.count.size();
  std::vector<double> temperature_k(n), soot_profile(n);
  out->profile.resize(n);
  out->soot_kg = 0.0;
  for (size_t j = 0; j < n; ++j) {
    const double cells_in_layer = static_cast<double>(std::max<int64_t>(sums.free_cells[j], 1));
    ProfileLayer& layer = out->profile[j];
    layer.y_m = (static_cast<double>(sums.j_min + static_cast<int>(j)) + 0.5) * h;
    layer.particles_per_cell = sums.count[j] / cells_in_layer;
    layer.soot_kg_m3 = layer.particles_per_cell * soot_per_count;
    layer.temperature_c = kAmbientTemperatureC + sums.rise[j] / cells_in_layer;
    soot_profile[j] = layer.soot_kg_m3;
    temperature_k[j] = layer.temperature_c + 273.15;
    out->soot_kg += sums.count[j] * soot_per_count * h * h * h;
  }
  const double floor_m = sums.j_min * h;
  out->layer_height_m = floor_m + FractionOfMaxHeight(soot_profile, h, 0.5, kLayerMinSootKgM3);
  const physics::TwoZone zones = physics::JanssensTranTwoZone(temperature_k, h);
  out->layer_height_thermal_m = floor_m + zones.interface_m;
  out->upper_temperature_c = zones.upper_k - 273.15;
  out->lower_temperature_c = zones.lower_k - 273.15;
}

}  // namespace

absl::Status RoomObserver::CellFields(std::vector<float>* soot_kg_m3,
                                      std::vector<float>* temperature_c) const {
  if (!observed_) return absl::FailedPreconditionError("RoomObserver: nothing observed yet");
  soot_kg_m3->resize(counts_.size());
  temperature_c->resize(counts_.size());
  for (size_t n = 0; n < counts_.size(); ++n) {
    const double count = static_cast<double>(counts_[n]);
    (*soot_kg_m3)[n] = static_cast<float>(count * last_soot_per_count_);
    (*temperature_c)[n] = static_cast<float>(
        kAmbientTemperatureC + MixedRiseK(heat_sum_[n], mass_sum_[n], count, last_rho0_));
  }
  return absl::OkStatus();
}

absl::StatusOr<RoomObservation> RoomObserver::Observe(const Simulation& sim) {
  const Solver& solver = sim.solver();
  if (absl::Status st = solver.ReadDensity(&counts_); !st.ok()) return st;
  if (absl::Status st = solver.ReadParticles(&particles_); !st.ok()) return st;
  const int nx = cells_.nx();
  const int ny = cells_.ny();
  const int nz = cells_.nz();
  const double h = cells_.cell_size_m();
  const double rho0 = sim.params().target_particles_per_cell;
  const int64_t next_serial = sim.next_serial();

  // Per interior cell, over its particles: the mass each stands for (relative to a particle of
  // ambient air) and that mass times its temperature rise (birth rise * warmth).
  heat_sum_.assign(counts_.size(), 0.0f);
  mass_sum_.assign(counts_.size(), 0.0f);
  const BirthLedger& births = sim.births();
  if (warmth_exponents_.empty()) {
    for (const SpaceSurface& surface : SpaceSurfaces(cells_)) {
      const double tau_s = surface.WallCoolingTimeS();
      warmth_exponents_.push_back(tau_s > 0.0 ? static_cast<float>(sim.params().heat_decay_s / tau_s)
                                              : 1.0f);
    }
  }
  for (size_t p = 0; p < particles_.size(); ++p) {
    const CellCoord c = cells_.CellOf(particles_.x[p], particles_.y[p], particles_.z[p]);
    if (c.i < 0 || c.j < 0 || c.k < 0 || c.i >= nx || c.j >= ny || c.k >= nz) continue;
    // A particle in an internal opening's cell cools as the first space's gas does.
    const int space = std::max(0, cells_.SpaceOf(cells_.Index(c)));
    const float warmth = std::pow(particles_.heat[p], warmth_exponents_[static_cast<size_t>(space)]);
    const float birth_rise_k = births.Lookup(particles_.id[p], next_serial);
    const auto mass = static_cast<float>(ParticleAirMass(birth_rise_k));
    const size_t n = InteriorIndex(cells_, c.i, c.j, c.k);
    heat_sum_[n] += mass * birth_rise_k * warmth;
    mass_sum_[n] += mass;
  }
  const double soot_per_count = sim.soot_per_particle_kg() / (h * h * h);
  observed_ = true;
  last_rho0_ = rho0;
  last_soot_per_count_ = soot_per_count;
  auto cell_rise_k = [&](size_t n) {
    return MixedRiseK(heat_sum_[n], mass_sum_[n], static_cast<double>(counts_[n]), rho0);
  };

  RoomObservation out;
  out.time_s = sim.time_s();
  out.counters = sim.counters();
  out.soot = sim.soot();
  out.fires = sim.fires();
  out.openings = opening_flows_.Measure(particles_, out.time_s, sim.soot_per_particle_kg());

  // Horizontal sums over the free cells of each layer: of the room, and of each space.
  const size_t space_count = cells_.spaces().size();
  std::vector<LayerSums> sums(space_count + 1);  // the spaces, then the whole room
  for (size_t s = 0; s <= space_count; ++s) {
    const int j_min = s < space_count ? cells_.spaces()[s].j_min : 0;
    const int j_max = s < space_count ? cells_.spaces()[s].j_max : ny;
    const auto layers = static_cast<size_t>(j_max - j_min);
    sums[s] = {j_min, std::vector<double>(layers, 0.0), std::vector<double>(layers, 0.0),
               std::vector<int64_t>(layers, 0)};
  }
  size_t n = 0;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i, ++n) {
        const int64_t at = cells_.Index(i, j, k);
        if (cells_.Type(at) != CellType::kFree) continue;
        const double rise = cell_rise_k(n);
        const int space = cells_.SpaceOf(at);
        for (const size_t s : {static_cast<size_t>(space), space_count}) {
          if (s > space_count) continue;  // an internal opening's cell: no space
          LayerSums& sum = sums[s];
          const auto layer = static_cast<size_t>(j - sum.j_min);
          sum.count[layer] += counts_[n];
          sum.rise[layer] += rise;
          ++sum.free_cells[layer];
          if (space_count == 1) break;  // the one space is the room
        }
      }
    }
  }
  SpaceObservation room;
  ReadZones(sums[space_count > 1 ? space_count : 0], h, soot_per_count, &room);
  out.layer_height_m = room.layer_height_m;
  out.layer_height_thermal_m = room.layer_height_thermal_m;
  out.upper_temperature_c = room.upper_temperature_c;
  out.lower_temperature_c = room.lower_temperature_c;
  out.profile = std::move(room.profile);
  for (size_t s = 0; s < space_count; ++s) {
    SpaceObservation space;
    space.name = cells_.spaces()[s].name;
    ReadZones(sums[s], h, soot_per_count, &space);
    out.spaces.push_back(std::move(space));
  }

  for (Probe& probe : probes_) {
    // Mean count and temperature rise over the free cells of the 3x3 block round the probe's
    // column in cell layer j; false when none of them is free.
    auto layer_mean = [&](int j, double* count, double* rise) {
      double count_sum = 0.0;
      double rise_sum = 0.0;
      int block = 0;
      for (int dk = -1; dk <= 1; ++dk) {
        for (int di = -1; di <= 1; ++di) {
          const int i = probe.cell.i + di;
          const int k = probe.cell.k + dk;
          if (i < 0 || k < 0 || i >= nx || k >= nz) continue;
          const int64_t at = cells_.Index(i, j, k);
          if (cells_.Type(at) != CellType::kFree || cells_.SpaceOf(at) != probe.space) continue;
          const size_t m = InteriorIndex(cells_, i, j, k);
          count_sum += counts_[m];
          rise_sum += cell_rise_k(m);
          ++block;
        }
      }
      if (block == 0) return false;
      *count = count_sum / static_cast<double>(block);
      *rise = rise_sum / static_cast<double>(block);
      return true;
    };
    double count_below = 0.0, rise_below = 0.0, count_above = 0.0, rise_above = 0.0;
    const bool has_below = layer_mean(probe.layer_below, &count_below, &rise_below);
    const bool has_above = layer_mean(probe.layer_above, &count_above, &rise_above);
    double w = probe.weight_above;
    if (!has_above) w = 0.0;
    if (!has_below) w = has_above ? 1.0 : 0.0;
    const double count = (1.0 - w) * count_below + w * count_above;
    const double rise = (1.0 - w) * rise_below + w * rise_above;
    ProbeObservation reading;
    reading.name = probe.name;
    reading.particles_per_cell = count;
    reading.soot_kg_m3 = reading.particles_per_cell * soot_per_count;
    reading.temperature_c = kAmbientTemperatureC + rise;
    const double extinction_per_m = physics::ExtinctionCoefficientPerM(reading.soot_kg_m3);
    reading.visibility_m =
        extinction_per_m > 0.0
            ? std::min(physics::kMaxVisibilityM, probe.visibility_factor / extinction_per_m)
            : physics::kMaxVisibilityM;
    reading.optical_density_per_m = physics::OpticalDensityPerM(reading.soot_kg_m3);
    reading.obscuration_percent_per_m = physics::ObscurationPercentPerM(reading.soot_kg_m3);
    reading.detector_activated =
        physics::SmokeDetectorActivated(reading.soot_kg_m3, probe.detector_threshold_percent_per_m);
    if (reading.detector_activated && !probe.activated_s.has_value()) {
      probe.activated_s = out.time_s;
    }
    reading.detector_activated_s = probe.activated_s;
    out.probes.push_back(std::move(reading));
  }
  return out;
}

std::vector<std::optional<double>> RoomObserver::detector_activations() const {
  std::vector<std::optional<double>> out;
  out.reserve(probes_.size());
  for (const Probe& probe : probes_) out.push_back(probe.activated_s);
  return out;
}

absl::Status RoomObserver::RestoreDetectorActivations(
    const std::vector<std::optional<double>>& activated_s) {
  if (activated_s.size() != probes_.size()) {
    return absl::InvalidArgumentError(absl::StrCat("probes: ", activated_s.size(),
                                                   " detector states for ", probes_.size(),
                                                   " probes"));
  }
  for (size_t p = 0; p < activated_s.size(); ++p) {
    if (activated_s[p].has_value() && !(std::isfinite(*activated_s[p]) && *activated_s[p] >= 0.0)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "probes[", p, "].detector_activated_s: must be finite and >= 0, got ", *activated_s[p]));
    }
  }
  for (size_t p = 0; p < activated_s.size(); ++p) probes_[p].activated_s = activated_s[p];
  return absl::OkStatus();
}

}  // namespace smoke::sim
