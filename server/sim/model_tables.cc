#include "server/sim/model_tables.h"

#include <algorithm>
#include <cmath>

namespace smoke::sim {

ModelTables ModelTables::Build(const ModelParams& params) {
  ModelTables t;
  const double rho0 = params.target_particles_per_cell;
  const double k = params.sigmoid_steepness;
  const double slope = params.overdense_slope;
  t.target_density = static_cast<float>(rho0);
  // Counts up to where f stops changing: 2 rho0, or where the over-dense tail reaches -2.
  const double last = slope > 0.0 ? 2.0 * rho0 + rho0 / slope : 2.0 * rho0;
  const size_t size = static_cast<size_t>(std::ceil(last)) + 1;
  t.attraction.resize(size);
  for (size_t c = 0; c < size; ++c) {
    const double rho = static_cast<double>(c);
    double f;
    if (rho <= 2.0 * rho0) {
      f = std::tanh(k * (rho0 - rho) / rho0) / std::tanh(k);
    } else {
      f = std::max(-2.0, -1.0 - slope * (rho - 2.0 * rho0) / rho0);
    }
    t.attraction[c] = static_cast<float>(f);
  }
  t.no_flux_walls = params.wall_mode != WallMode::kSaturated;
  t.mirror_walls = params.wall_mode == WallMode::kMirror;

  t.sample_count = SampleCountForLevels(params.sample_levels);
  t.relative_heat = params.bias_mode == BiasMode::kRelative;
  const double rise = params.rise_bias;
  const double sink = params.sink_bias;
  const auto& pattern = SamplePattern();
  const double hold = rise / (1.0 + rise);
  for (int j = 0; j < kSampleCount; ++j) {
    const double up = pattern[j].up;
    const double down = pattern[j].down;
    const double w = params.equal_level_weights ? 1.0 : static_cast<double>(pattern[j].weight);
    // attract_j(h) = w_j (1 + rise h up_j - hold h down_j + sink (1 - h) down_j)
    t.attract_base[j] = static_cast<float>(w * (1.0 + sink * down));
    t.attract_slope[j] = static_cast<float>(w * (rise * up - hold * down - sink * down));
    if (params.bias_mode == BiasMode::kMultiply) {
      t.repel_base[j] = t.attract_base[j];
      t.repel_slope[j] = t.attract_slope[j];
    } else {
      t.repel_base[j] = static_cast<float>(w);
      t.repel_slope[j] = 0.0f;
    }
  }
  return t;
}

}  // namespace smoke::sim
