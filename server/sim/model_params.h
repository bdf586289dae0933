// ModelParams: the model's settings with defaults applied and ranges checked, in the units the
// solvers use. The single place where SimSettings' defaults and limits are defined.
#ifndef SMOKE_SERVER_SIM_MODEL_PARAMS_H_
#define SMOKE_SERVER_SIM_MODEL_PARAMS_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::sim {

enum class BiasMode { kMultiply, kBuoyant, kRelative };
enum class WallMode { kSaturated, kNoFlux, kMirror };

inline constexpr double kDefaultTurbulentDiffusivityM2PerS = 0.005;
inline constexpr double kMaxTurbulentDiffusivityM2PerS = 1.0;

struct ModelParams {
  double dt_s = 0.1;
  double speed_scale_m_per_s = 0.6;
  double target_particles_per_cell = 4.0;
  double sigmoid_steepness = 3.0;
  int sample_levels = 2;
  int64_t particle_budget = 1'000'000;
  uint64_t seed = 1;
  smoke::v1::Backend backend = smoke::v1::BACKEND_AUTO;
  double heat_decay_s = 400.0;
  double thin_cooling_factor = 2.0;
  double rise_bias = 1.8;
  double sink_bias = 0.1;
  BiasMode bias_mode = BiasMode::kRelative;
  double overdense_slope = 1.0;
  WallMode wall_mode = WallMode::kMirror;
  double turbulent_diffusivity_m2_per_s = kDefaultTurbulentDiffusivityM2PerS;
  // The compression flow's relaxation time (compression_flow.h); 0: off.
  double compression_relaxation_s = 1.0;
  // The paper's model (MODEL_PRESET_PAPER): every sample's term weighs 1 (no level weights),
  // and the fire physics drives no flow (births on the burner; no ceiling jet, no vent flow,
  // openings open whole).
  bool equal_level_weights = false;
  bool fire_flows = true;

  // The defaults of MODEL_PRESET_PAPER (the unset fields of a paper-preset SimSettings).
  static ModelParams Paper();
  // The per-axis amplitude of the turbulent kick, sqrt(3) sqrt(2 D dt) (particle_motion.h).
  double TurbulentKickM() const;
  // The same amplitude as the float every solver adds to its moves, and which the codec's
  // decoder redraws the kick with: one rounding, in one place.
  float TurbulentKickFloatM() const { return static_cast<float>(TurbulentKickM()); }

  static constexpr int64_t kMaxParticleBudget = 100'000'000;
  static constexpr double kMaxTargetParticlesPerCell = 1000.0;
  static constexpr double kMaxSigmoidSteepness = 50.0;
  static constexpr double kMaxOverdenseSlope = 10.0;
  // Longest sample vector, in cells: the bound on |a| used for sub-stepping.
  static constexpr double kMaxSampleLengthCells = 3.4641016151377544;  // |(2, 2, 2)|

  // Applies defaults to unset fields and checks every set one. InvalidArgument names the field
  // (relative to SimSettings, for example "dt_s: must be finite and > 0, got -1").
  static absl::StatusOr<ModelParams> FromSettings(const smoke::v1::SimSettings& settings);

  // The most cells one step may move a particle along an axis: the sampled velocity's
  // (speed_scale * dt * kMaxSampleLengthCells) plus the turbulent kick's (TurbulentKickM()),
  // over h.
  double MaxStepCells(double cell_size_m) const {
    return (speed_scale_m_per_s * dt_s * kMaxSampleLengthCells + TurbulentKickM()) / cell_size_m;
  }
  // InvalidArgument ("speed_scale_m_per_s: ...", relative to SimSettings) when a step could move
  // a particle further than kMaxStepCells cells: sub-steps are capped there, and past it a
  // particle could cross a one-cell wall.
  absl::Status CheckStepLength(double cell_size_m) const;
  static constexpr double kMaxStepCells = 16.0;  // = kMaxSubSteps in particle_motion.h
};

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_MODEL_PARAMS_H_
