#include "server/sim/room_observer.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "server/physics/tenability.h"
#include "server/physics/two_zone.h"
#include "server/sim/vertical_profile.h"

namespace smoke::sim {
namespace {

constexpr double kKelvinOffset = 273.15;

// Index of interior cell (i, j, k) in Solver::ReadDensity's order: x fastest, then y, then z.
size_t InteriorIndex(const CellMap& cells, int i, int j, int k) {
  return (static_cast<size_t>(k) * static_cast<size_t>(cells.ny()) + static_cast<size_t>(j)) *
             static_cast<size_t>(cells.nx()) +
         static_cast<size_t>(i);
}

}  // namespace

RoomObserver::RoomObserver(const google::protobuf::RepeatedPtrField<smoke::v1::Probe>& probes,
                           const CellMap& cells)
    : cells_(cells) {
  const double h = cells.cell_size_m();
  for (const smoke::v1::Probe& p : probes) {
    // Cell-layer centres are at (j + 1/2) h; clamped to the room's rows.
    const double row = std::clamp(p.position_m().y() / h - 0.5, 0.0, cells.ny() - 1.0);
    const int below = static_cast<int>(std::floor(row));
    probes_.push_back(Probe{
        p.name(),
        cells.CellOf(static_cast<float>(p.position_m().x()), static_cast<float>(p.position_m().y()),
                     static_cast<float>(p.position_m().z())),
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

double RoomObserver::WallCoolingTimeS(const CellMap& cells) {
  const double h = cells.cell_size_m();
  const double x = cells.nx() * h, y = cells.ny() * h, z = cells.nz() * h;
  const double volume_over_area = x * y * z / (2.0 * (x * y + y * z + x * z));
  // rho_a cp of ambient air (1.2 kg/m^3, 1005 J/(kg K)).
  return 1.2 * 1005.0 * volume_over_area / kWallHeatTransferWPerM2K;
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

  // Heat per interior cell: sum of (birth rise * warmth) over its particles.
  heat_sum_.assign(counts_.size(), 0.0f);
  const BirthLedger& births = sim.births();
  const float warmth_exponent =
      static_cast<float>(sim.params().heat_decay_s / WallCoolingTimeS(cells_));
  for (size_t p = 0; p < particles_.size(); ++p) {
    const CellCoord c = cells_.CellOf(particles_.x[p], particles_.y[p], particles_.z[p]);
    if (c.i < 0 || c.j < 0 || c.k < 0 || c.i >= nx || c.j >= ny || c.k >= nz) continue;
    const float warmth = std::pow(particles_.heat[p], warmth_exponent);
    heat_sum_[InteriorIndex(cells_, c.i, c.j, c.k)] +=
        births.Lookup(particles_.id[p], next_serial) * warmth;
  }
  const double soot_per_count = sim.soot_per_particle_kg() / (h * h * h);
  auto cell_rise_k = [&](size_t n) {
    return static_cast<double>(heat_sum_[n]) / std::max(static_cast<double>(counts_[n]), rho0);
  };

  RoomObservation out;
  out.time_s = sim.time_s();
  out.counters = sim.counters();
  out.soot = sim.soot();
  out.fires = sim.fires();

  // Horizontal means over the free cells of each layer.
  std::vector<double> count_mean(static_cast<size_t>(ny), 0.0);
  std::vector<double> rise_mean(static_cast<size_t>(ny), 0.0);
  std::vector<int64_t> free_cells(static_cast<size_t>(ny), 0);
  size_t n = 0;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i, ++n) {
        if (cells_.Type(cells_.Index(i, j, k)) != CellType::kFree) continue;
        count_mean[static_cast<size_t>(j)] += counts_[n];
        rise_mean[static_cast<size_t>(j)] += cell_rise_k(n);
        ++free_cells[static_cast<size_t>(j)];
      }
    }
  }
  std::vector<double> temperature_k(static_cast<size_t>(ny));
  std::vector<double> soot_profile(static_cast<size_t>(ny));
  out.profile.resize(static_cast<size_t>(ny));
  for (size_t j = 0; j < static_cast<size_t>(ny); ++j) {
    const double cells_in_layer = static_cast<double>(std::max<int64_t>(free_cells[j], 1));
    ProfileLayer& layer = out.profile[j];
    layer.y_m = (static_cast<double>(j) + 0.5) * h;
    layer.particles_per_cell = count_mean[j] / cells_in_layer;
    layer.soot_kg_m3 = layer.particles_per_cell * soot_per_count;
    layer.temperature_c = kAmbientTemperatureC + rise_mean[j] / cells_in_layer;
    soot_profile[j] = layer.soot_kg_m3;
    temperature_k[j] = layer.temperature_c + kKelvinOffset;
  }
  out.layer_height_m = FractionOfMaxHeight(soot_profile, h, 0.5, kLayerMinSootKgM3);
  const physics::TwoZone zones = physics::JanssensTranTwoZone(temperature_k, h);
  out.layer_height_thermal_m = zones.interface_m;
  out.upper_temperature_c = zones.upper_k - kKelvinOffset;
  out.lower_temperature_c = zones.lower_k - kKelvinOffset;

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
          if (cells_.Type(cells_.Index(i, j, k)) != CellType::kFree) continue;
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
