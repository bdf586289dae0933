// ModelTables: the lookup tables of the update formula, built once per room from ModelParams.
//
// Attraction f(rho), indexed by the integer particle count of a cell:
//   f(rho) = tanh(k (rho0 - rho) / rho0) / tanh(k)   for rho <= 2 rho0,
// so f(0) = 1, f(rho0) = 0, f(2 rho0) = -1 exactly, steeper around rho0 for larger k. Beyond
// 2 rho0 it saturates at -1 (the paper), or with overdense_slope > 0 keeps falling,
// -1 - slope (rho - 2 rho0) / rho0, down to -2, so dense smoke keeps a gradient (see
// docs/model.md). Counts past the table's end read its last entry.
//
// Solid cells hold the sentinel count kSolidCount. What a sample that lands in one reads is a
// modelling choice (see docs/model.md for the measurements behind the default):
//   WallMode::kSaturated: full, f = -1 (the paper). A wall pushes like dense smoke, so the row
//     under a ceiling stays thin while the layer is below 2 rho0, and packs once it is above.
//   WallMode::kNoFlux: the last free cell on the sample's way into the wall (c + m s / level,
//     m = level - 1 .. 0; at worst the particle's own cell): a zero-gradient wall that blocks
//     smoke without pushing or pulling it, so a layer spreads along a ceiling at its own density.
//   WallMode::kMirror (default): the mirror image in the wall. With the first solid step w
//     (the wall between steps w - 1 and w), step `level` reads step 2w - 1 - level, which lies
//     behind the particle's own cell when negative; if that cell is solid too, the last free
//     one (w - 1). Also zero-gradient, and the rows next to a wall read their own density
//     through it: with kNoFlux the second row from a ceiling never sees itself and packs.
//
// Bias, linear in heat h in [0, 1] for each sample j (up_j, down_j and the level weight w_j
// from SamplePattern):
//   attract_j(h) = w_j (1 + rise h up_j - rise/(1+rise) h down_j + sink (1 - h) down_j)
//   repel_j(h)   = attract_j(h)   (BiasMode::kMultiply: the paper, the bias scales f s whatever
//                                  the sign of f)
//                = w_j            (BiasMode::kBuoyant: the bias shapes attraction only)
//                = w_j            (BiasMode::kRelative, the same, with h replaced below)
// The weight scales the sample's term only; the normaliser sum_j |f_j| is the paper's.
// BiasMode::kRelative (relative_heat): sample j's bias takes h - E_j instead of h, where E_j,
// the gas the particle would displace, is the cooler of
//   W_j = Warmth(heat units, count) of the cell the sample reads (c + s_j): the heat of its
//         particles over max(count, rho0), so a thin cell is partly clear, cold air, and a wall
//         or an opening (no particles) reads 0; and
//   R_j = RowWarmth of that cell's horizontal cell layer: the heat of all its particles over
//         max(their count, rho0 x its free cells), the layer's mean, its hydrostatic environment.
// So a uniform layer is neutral (W_j = R_j = h: no packing under the ceiling), clear air below
// a layer holds it up (W_j = 0), and a plume column wider than the samples reach, whose own
// cells are as warm as it is, still rises against the cooler layer mean at each height.
// Heat is summed in fixed point, the same totals in any order on every backend: HeatUnits per
// particle for a cell (heat x 2^16, truncated), RowHeatUnits (HeatUnits / 2^8) for a cell layer,
// exact in 32 bits while a layer holds fewer than 2^24 particles.
// Hot particles are drawn up and held back from spreading down, in the ratio 1 + rise either
// way for vertical samples; cold ones (h -> 0) lean slightly down.
// and the weight of sample j is f_j * (f_j >= 0 ? attract_j(h) : repel_j(h)). Both are stored
// as base + h * slope so that solvers may factor the heat out of a per-cell sum.
#ifndef SMOKE_SERVER_SIM_MODEL_TABLES_H_
#define SMOKE_SERVER_SIM_MODEL_TABLES_H_

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "server/sim/model_params.h"
#include "server/sim/sample_pattern.h"

namespace smoke::sim {

struct ModelTables {
  // The grid value of a solid cell; no free cell can hold that many particles.
  static constexpr uint32_t kSolidCount = 0xFFFFFFFFu;

  std::vector<float> attraction;  // f by particle count; never empty
  bool no_flux_walls = true;      // WallMode::kNoFlux or kMirror
  bool mirror_walls = true;       // WallMode::kMirror
  std::array<float, kSampleCount> attract_base{};
  std::array<float, kSampleCount> attract_slope{};
  std::array<float, kSampleCount> repel_base{};
  std::array<float, kSampleCount> repel_slope{};
  int sample_count = kSampleCount;  // samples in use (SampleCountForLevels)
  bool relative_heat = false;        // BiasMode::kRelative
  float target_density = 8.0f;      // rho0

  static ModelTables Build(const ModelParams& params);

  static constexpr float kHeatUnitsPerHeat = 65536.0f;
  // A particle's heat in [0, 1] in the fixed-point units a cell's heat is summed in.
  static uint32_t HeatUnits(float heat) {
    return static_cast<uint32_t>(std::clamp(heat, 0.0f, 1.0f) * kHeatUnitsPerHeat);
  }
  // The warmth of a cell whose particles' heat sums to `heat_units` (any count, kSolidCount
  // included: a wall holds no heat and reads 0).
  float Warmth(uint32_t heat_units, uint32_t count) const {
    return static_cast<float>(heat_units) * (1.0f / kHeatUnitsPerHeat) /
           std::max(static_cast<float>(count), target_density);
  }
  static constexpr float kRowHeatUnitsPerHeat = 256.0f;
  // A particle's heat in the units a cell layer's heat is summed in.
  static uint32_t RowHeatUnits(float heat) { return HeatUnits(heat) >> 8; }
  // The mean warmth of a cell layer with `free_cells` free cells whose `count` particles' heat
  // sums to `row_units` (a layer with no free cell reads 0).
  float RowWarmth(uint32_t row_units, uint32_t count, uint32_t free_cells) const {
    return static_cast<float>(row_units) * (1.0f / kRowHeatUnitsPerHeat) /
           std::max(static_cast<float>(count),
                    target_density * static_cast<float>(std::max(free_cells, 1u)));
  }

  // f of a free cell holding `count` particles (any count but kSolidCount).
  float F(uint32_t count) const {
    return attraction[count < attraction.size() ? count : attraction.size() - 1];
  }
  // f of sample j of a particle whose cell has grid value grid[0], for any grid layout:
  // `at(m)` returns the grid value m steps of the sample's direction away from that cell, for m
  // in [1 - level, level] (negative: the opposite direction; the 3-cell halo holds them).
  template <typename At>
  float SampleF(int level, const At& at) const {
    uint32_t count = at(level);
    if (count != kSolidCount) return F(count);
    if (!no_flux_walls) return -1.0f;
    // The first solid step; the wall lies just before it.
    int wall = 1;
    while (at(wall) != kSolidCount) ++wall;
    if (mirror_walls) {
      // The mirror image of step `level` in that wall; may lie behind the own cell (m < 0).
      count = at(2 * wall - 1 - level);
      if (count != kSolidCount) return F(count);
    }
    return F(at(wall - 1));
  }
};

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_MODEL_TABLES_H_
