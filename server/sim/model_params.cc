#include "server/sim/model_params.h"

#include <cmath>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace smoke::sim {
namespace {

absl::Status Bad(absl::string_view field, absl::string_view rule, double got) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": must be ", rule, ", got ", got));
}

// Checks lo < value <= hi (or lo <= value when lo_inclusive), value finite.
absl::Status CheckRange(absl::string_view field, double value, double lo, bool lo_inclusive,
                        double hi) {
  const bool ok = std::isfinite(value) && (lo_inclusive ? value >= lo : value > lo) && value <= hi;
  if (ok) return absl::OkStatus();
  const std::string rule = std::isinf(hi)
                               ? absl::StrCat("finite and ", lo_inclusive ? ">= " : "> ", lo)
                               : absl::StrCat("in ", lo_inclusive ? "[" : "(", lo, ", ", hi, "]");
  return Bad(field, rule, value);
}

constexpr double kInf = HUGE_VAL;

}  // namespace

ModelParams ModelParams::Paper() {
  ModelParams p;
  p.target_particles_per_cell = 5.0;
  p.sample_levels = 3;
  p.bias_mode = BiasMode::kMultiply;
  p.wall_mode = WallMode::kSaturated;
  p.overdense_slope = 0.0;  // f saturates at -1
  p.thin_cooling_factor = 0.0;  // heat by age alone
  p.turbulent_diffusivity_m2_per_s = 0.0;
  p.compression_relaxation_s = 0.0;
  p.equal_level_weights = true;
  p.fire_flows = false;
  return p;
}

absl::StatusOr<ModelParams> ModelParams::FromSettings(const smoke::v1::SimSettings& s) {
  if (!smoke::v1::ModelPreset_IsValid(s.model_preset())) {
    return Bad("model_preset", "a known ModelPreset", s.model_preset());
  }
  ModelParams p = s.model_preset() == smoke::v1::MODEL_PRESET_PAPER ? Paper() : ModelParams();
  struct RealField {
    bool has;
    double value;
    const char* name;
    double lo;
    bool lo_inclusive;
    double hi;
    double* out;
  };
  const RealField reals[] = {
      {s.has_dt_s(), s.dt_s(), "dt_s", 0.0, false, 10.0, &p.dt_s},
      {s.has_speed_scale_m_per_s(), s.speed_scale_m_per_s(), "speed_scale_m_per_s", 0.0, false,
       100.0, &p.speed_scale_m_per_s},
      {s.has_target_particles_per_cell(), s.target_particles_per_cell(),
       "target_particles_per_cell", 1.0, true, kMaxTargetParticlesPerCell,
       &p.target_particles_per_cell},
      {s.has_sigmoid_steepness(), s.sigmoid_steepness(), "sigmoid_steepness", 0.0, false,
       kMaxSigmoidSteepness, &p.sigmoid_steepness},
      {s.has_heat_decay_s(), s.heat_decay_s(), "heat_decay_s", 0.0, false, kInf, &p.heat_decay_s},
      {s.has_thin_cooling_factor(), s.thin_cooling_factor(), "thin_cooling_factor", 0.0, true,
       kInf, &p.thin_cooling_factor},
      {s.has_rise_bias(), s.rise_bias(), "rise_bias", 0.0, true, kInf, &p.rise_bias},
      {s.has_sink_bias(), s.sink_bias(), "sink_bias", 0.0, true, kInf, &p.sink_bias},
      {s.has_overdense_slope(), s.overdense_slope(), "overdense_slope", 0.0, true,
       kMaxOverdenseSlope, &p.overdense_slope},
      {s.has_turbulent_diffusivity_m2_per_s(), s.turbulent_diffusivity_m2_per_s(),
       "turbulent_diffusivity_m2_per_s", 0.0, true, kMaxTurbulentDiffusivityM2PerS,
       &p.turbulent_diffusivity_m2_per_s},
      {s.has_compression_relaxation_s(), s.compression_relaxation_s(), "compression_relaxation_s",
       0.0, true, 1000.0, &p.compression_relaxation_s},
  };
  for (const RealField& f : reals) {
    if (!f.has) continue;
    if (absl::Status st = CheckRange(f.name, f.value, f.lo, f.lo_inclusive, f.hi); !st.ok()) {
      return st;
    }
    *f.out = f.value;
  }
  if (s.has_sample_levels()) {
    if (s.sample_levels() < 1 || s.sample_levels() > 3) {
      return Bad("sample_levels", "1, 2 or 3", s.sample_levels());
    }
    p.sample_levels = s.sample_levels();
  }
  if (s.has_particle_budget()) {
    if (s.particle_budget() < 1 || s.particle_budget() > kMaxParticleBudget) {
      return Bad("particle_budget", absl::StrCat("in [1, ", kMaxParticleBudget, "]"),
                 static_cast<double>(s.particle_budget()));
    }
    p.particle_budget = s.particle_budget();
  }
  if (s.has_seed()) p.seed = s.seed();
  if (!smoke::v1::Backend_IsValid(s.backend())) {
    return Bad("backend", "a known Backend", s.backend());
  }
  p.backend = s.backend() == smoke::v1::BACKEND_UNSPECIFIED ? smoke::v1::BACKEND_AUTO : s.backend();
  switch (s.bias_mode()) {
    case smoke::v1::BIAS_MODE_MULTIPLY:
      p.bias_mode = BiasMode::kMultiply;
      break;
    case smoke::v1::BIAS_MODE_BUOYANT:
      p.bias_mode = BiasMode::kBuoyant;
      break;
    case smoke::v1::BIAS_MODE_UNSPECIFIED:  // the preset's
      break;
    case smoke::v1::BIAS_MODE_RELATIVE:
      p.bias_mode = BiasMode::kRelative;
      break;
    default:
      return Bad("bias_mode", "a known BiasMode", s.bias_mode());
  }
  switch (s.wall_mode()) {
    case smoke::v1::WALL_MODE_SATURATED:
      p.wall_mode = WallMode::kSaturated;
      break;
    case smoke::v1::WALL_MODE_NO_FLUX:
      p.wall_mode = WallMode::kNoFlux;
      break;
    case smoke::v1::WALL_MODE_UNSPECIFIED:  // the preset's
      break;
    case smoke::v1::WALL_MODE_MIRROR:
      p.wall_mode = WallMode::kMirror;
      break;
    default:
      return Bad("wall_mode", "a known WallMode", s.wall_mode());
  }
  return p;
}

absl::Status ModelParams::CheckStepLength(double cell_size_m) const {
  const double cells = MaxStepCells(cell_size_m);
  if (cells <= kMaxStepCells) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(
      "speed_scale_m_per_s: with dt_s ", dt_s, " and cell_size_m ", cell_size_m,
      " a step may move a particle ", cells, " cells ((speed_scale_m_per_s * dt_s * ",
      kMaxSampleLengthCells, " + turbulent kick ", TurbulentKickM(),
      " m) / cell_size_m); at most ", kMaxStepCells,
      " are stable: lower the speed scale, dt or turbulent_diffusivity_m2_per_s"));
}

double ModelParams::TurbulentKickM() const {
  return std::sqrt(3.0) * std::sqrt(2.0 * turbulent_diffusivity_m2_per_s * dt_s);
}

}  // namespace smoke::sim
