// RoomObserver: what a room's smoke means to the people in it, read from a Simulation at one
// instant: soot and temperature per cell layer, the layer interface (soot-based, as the FDS
// reference's z_soot50, and thermal, as FDS's LAYER HEIGHT), the upper-layer temperature, and
// per probe soot, visibility, optical density, temperature and smoke-detector state.
//
//   RoomObserver observer(scenario.probes(), sim->cells());
//   absl::StatusOr<RoomObservation> now = observer.Observe(*sim);
//
// Fields, from the particles (docs/physics.md has the derivations):
//   * soot of a cell = count * soot_per_particle / h^3 (the room's pool shared equally);
//   * temperature rise of a cell: the mass-weighted mean (gases mixed at constant pressure keep
//     their enthalpy) of its particles' rises, birth rise * warmth, each particle standing for
//     the mass Ta / (Ta + birth rise) of ambient-air particle (the volume h^3 / rho0 at its birth
//     temperature), and of the clear ambient air that fills a cell with fewer than rho0
//     particles (rho0 - count such units). The model's heat h drives buoyancy *relative to the
//     surroundings*, which fades as a particle mixes into the layer (heat_decay_s, 400 s); the
//     layer's own temperature fades only as it loses heat to the walls, with the time constant
//     of a well-mixed gas volume behind its bounding surface,
//       tau_wall = rho_a cp (V / A) / kWallHeatTransferWPerM2K   (V, A: the room's volume and
//       surface; 72 s for the 4 x 3 x 4 m FDS room),
//     so warmth = h^(heat_decay_s / tau_wall): the same exponential with the slower constant;
//   * profiles are horizontal means over the free cells of each cell layer: of the whole room
//     (RoomObservation's own fields; in a one-space room the same as its space's) and of each
//     space of a building (RoomObservation::spaces, over that space's cells and layers); a
//     particle cools with the tau_wall of the space it is in, V and A being that space's;
//   * openings: the smoke through each opening both ways since the previous observation
//     (opening_flow.h);
//   * layer_height_m: the soot profile scanned down from the ceiling, where it first falls below
//     half its maximum (linear between cell centres); the room height until the densest layer
//     holds kLayerMinSootKgM3; 0 once even the lowest layer is above half;
//   * layer_height_thermal_m / upper / lower temperature: Janssens-Tran (physics/two_zone.h) on
//     the mean temperature profile;
//   * a probe reads, in each of the two cell layers whose centres bracket its height, the mean
//     over the free cells of its own space in the 3x3 block round its column, and interpolates linearly between
//     the two in height: the horizontal block damps the Poisson noise of single cells (~50 % at
//     rho0 = 4, ~12 % over the 18 cells), the interpolation keeps the reading at the probe's
//     height (a 3-cell tall block would read the smoke a cell above it: 0.25 m early on a
//     0.25 m grid, where the layer's leading edge crosses head height).
// Detector activation is latched: the first observation at or over the threshold gives its
// time, so its resolution is the interval between observations.
//
// Not thread-safe; Observe reads the solver (a GPU readback on the GPU backend).
#ifndef SMOKE_SERVER_SIM_ROOM_OBSERVER_H_
#define SMOKE_SERVER_SIM_ROOM_OBSERVER_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "google/protobuf/repeated_field.h"
#include "server/sim/cell_map.h"
#include "server/sim/opening_flow.h"
#include "server/sim/particle_set.h"
#include "server/sim/simulation.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::sim {

inline constexpr double kAmbientTemperatureC = 20.0;
// A layer counts once its densest cell layer holds this much soot on average (kg/m^3): the FDS
// reference's threshold for z_soot50 (below it FDS visibility sits at its 30 m cap).
inline constexpr double kLayerMinSootKgM3 = 1e-5;

struct ProfileLayer {
  double y_m = 0.0;  // cell-centre height
  double particles_per_cell = 0.0;
  double soot_kg_m3 = 0.0;
  double temperature_c = kAmbientTemperatureC;
};

struct ProbeObservation {
  std::string name;
  double particles_per_cell = 0.0;
  double soot_kg_m3 = 0.0;
  double temperature_c = kAmbientTemperatureC;
  double visibility_m = 0.0;
  double optical_density_per_m = 0.0;
  double obscuration_percent_per_m = 0.0;
  bool detector_activated = false;
  std::optional<double> detector_activated_s;  // first observation at or over the threshold
};

// One space of a building (CellMap::spaces()), read as the room is (heights in the room frame).
struct SpaceObservation {
  std::string name;
  double layer_height_m = 0.0;
  double layer_height_thermal_m = 0.0;
  double upper_temperature_c = kAmbientTemperatureC;
  double lower_temperature_c = kAmbientTemperatureC;
  double soot_kg = 0.0;  // in the space's free cells
  std::vector<ProfileLayer> profile;  // its cell layers, bottom first
};

struct RoomObservation {
  double time_s = 0.0;
  SimCounters counters;
  SootBudget soot;
  double layer_height_m = 0.0;
  double layer_height_thermal_m = 0.0;
  double upper_temperature_c = kAmbientTemperatureC;
  double lower_temperature_c = kAmbientTemperatureC;
  std::vector<ProfileLayer> profile;  // bottom first
  std::vector<SpaceObservation> spaces;  // CellMap::spaces() order
  std::vector<ProbeObservation> probes;  // scenario order
  // Smoke through each opening since the previous observation (CellMap::openings() order;
  // opening_flow.h).
  std::vector<OpeningFlow> openings;
  std::vector<FireReading> fires;
};

// The mass a particle born `birth_rise_k` above ambient stands for, in particles of ambient air:
// the volume h^3 / rho0 at Ta + rise, so Ta / (Ta + rise). It keeps that mass as it cools.
double ParticleAirMass(double birth_rise_k);

// The temperature rise of a cell whose particles' masses sum to `mass_sum` and their masses times
// rises to `mass_rise_sum`, holding `count` particles against rho0: gases mixed at constant
// pressure keep their enthalpy, so the mass-weighted mean over the particles and the clear
// ambient air that fills a cell short of rho0 (rho0 - count particles' worth). 0 for an empty
// cell.
double MixedRiseK(double mass_rise_sum, double mass_sum, double count, double rho0);

class RoomObserver {
 public:
  // `probes` (validated: inside the room, in free cells) are copied; `cells` is borrowed.
  RoomObserver(const google::protobuf::RepeatedPtrField<smoke::v1::Probe>& probes,
               const CellMap& cells);

  // Errors: those of the solver's reads.
  absl::StatusOr<RoomObservation> Observe(const Simulation& sim);

  // Read-only, from the last Observe: per interior cell (x fastest, then y, then z) the soot
  // density (kg/m^3) and the gas temperature (degrees C) that its profiles average, i.e. the
  // fields of the header comment above. Overwrites both vectors. FailedPrecondition before the
  // first Observe.
  absl::Status CellFields(std::vector<float>* soot_kg_m3, std::vector<float>* temperature_c) const;

  // The latched detector activation times, per probe in scenario order (nullopt: not yet), for
  // saving a room; Restore puts a saved list back (InvalidArgument for another probe count or
  // a non-finite or negative time).
  std::vector<std::optional<double>> detector_activations() const;
  absl::Status RestoreDetectorActivations(const std::vector<std::optional<double>>& activated_s);

 private:
  struct Probe {
    std::string name;
    CellCoord cell;
    int space = 0;  // the probe's block reads the cells of its own space only
    // The two cell layers whose centres bracket the probe's height (equal at the floor and
    // ceiling rows) and the weight of the upper one.
    int layer_below = 0;
    int layer_above = 0;
    double weight_above = 0.0;
    double visibility_factor;
    double detector_threshold_percent_per_m;
    std::optional<double> activated_s;
  };
  const CellMap& cells_;
  std::vector<Probe> probes_;
  std::vector<uint32_t> counts_;  // scratch
  ParticleSet particles_;         // scratch
  OpeningFlowMeter opening_flows_;
  std::vector<float> heat_sum_;   // scratch: per interior cell, sum of mass * birth rise * warmth
  std::vector<float> mass_sum_;   // scratch: per interior cell, sum of the particles' masses
  std::vector<float> warmth_exponents_;  // per space: heat_decay_s / tau_wall (first Observe)
  // Of the last Observe, for CellFields: rho0 and the soot density one particle gives a cell.
  bool observed_ = false;
  double last_rho0_ = 0.0;
  double last_soot_per_count_ = 0.0;
};

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_ROOM_OBSERVER_H_
