#include "server/sim/model_tables.h"

#include <cmath>

#include "gtest/gtest.h"
#include "server/sim/sample_pattern.h"

namespace smoke::sim {
namespace {

TEST(ModelTablesTest, AttractionHitsItsEndpointsExactly) {
  ModelParams p;
  p.target_particles_per_cell = 8.0;
  p.overdense_slope = 0.0;
  const ModelTables t = ModelTables::Build(p);
  EXPECT_FLOAT_EQ(t.F(0), 1.0f);
  EXPECT_NEAR(t.F(8), 0.0f, 1e-7);
  EXPECT_FLOAT_EQ(t.F(16), -1.0f);
  EXPECT_FLOAT_EQ(t.F(1000), -1.0f);  // saturates without the over-dense slope
}

TEST(ModelTablesTest, SolidSamplesReadFullOrTheLastFreeCellOnTheirWay) {
  constexpr uint32_t kSolid = ModelTables::kSolidCount;
  // Grid values along a level-3 sample's ray: own cell, then 1, 2, 3 steps away.
  const uint32_t ray[4] = {4, 0, kSolid, kSolid};
  const auto at = [&](int m) { return ray[m]; };
  ModelParams p;
  p.wall_mode = WallMode::kSaturated;
  EXPECT_FLOAT_EQ(ModelTables::Build(p).SampleF(3, at), -1.0f);
  p.wall_mode = WallMode::kNoFlux;
  const ModelTables no_flux = ModelTables::Build(p);
  EXPECT_FLOAT_EQ(no_flux.SampleF(3, at), 1.0f);                   // reads the empty cell at m = 1
  EXPECT_FLOAT_EQ(no_flux.SampleF(1, [&](int m) { return m == 0 ? 4u : kSolid; }),
                  no_flux.F(4));                                   // right at the wall: own cell
  EXPECT_FLOAT_EQ(no_flux.SampleF(1, [](int) { return 0u; }), 1.0f);  // free cells read as they are
  // Any free-cell count, however large, reads the density table, never the wall.
  EXPECT_FLOAT_EQ(no_flux.SampleF(1, [&](int) { return kSolid - 1; }), -2.0f);
}

TEST(ModelTablesTest, AttractionFallsMonotonicallyAndSteepnessSharpensIt) {
  ModelParams soft;
  soft.target_particles_per_cell = 8.0;
  soft.sigmoid_steepness = 1.0;
  ModelParams sharp = soft;
  sharp.sigmoid_steepness = 6.0;
  const ModelTables a = ModelTables::Build(soft);
  const ModelTables b = ModelTables::Build(sharp);
  for (uint32_t c = 1; c <= 16; ++c) {
    EXPECT_LT(a.F(c), a.F(c - 1)) << c;
    EXPECT_LT(b.F(c), b.F(c - 1)) << c;
  }
  // Near rho0 the steep table responds more to one extra particle.
  EXPECT_GT(std::fabs(b.F(7) - b.F(8)), std::fabs(a.F(7) - a.F(8)));
}

TEST(ModelTablesTest, OverdenseSlopeKeepsAGradientInsideDenseSmoke) {
  ModelParams p;
  p.target_particles_per_cell = 8.0;
  p.overdense_slope = 0.5;
  const ModelTables t = ModelTables::Build(p);
  EXPECT_FLOAT_EQ(t.F(16), -1.0f);
  EXPECT_FLOAT_EQ(t.F(24), -1.5f);
  EXPECT_FLOAT_EQ(t.F(32), -2.0f);
  EXPECT_FLOAT_EQ(t.F(500), -2.0f);
}

TEST(ModelTablesTest, HotParticlesFavourUpwardSamplesAndColdOnesSinkSlightly) {
  ModelParams p;
  p.rise_bias = 1.5;
  p.sink_bias = 0.1;
  const ModelTables t = ModelTables::Build(p);
  const auto& pattern = SamplePattern();
  for (int j = 0; j < kSampleCount; ++j) {
    // Relative to the sample's level weight, which scales its whole term.
    const float w = pattern[j].weight;
    const float hot = (t.attract_base[j] + 1.0f * t.attract_slope[j]) / w;
    const float cold = t.attract_base[j] / w;
    if (pattern[j].dy > 0) {
      EXPECT_FLOAT_EQ(hot, 1.0f + 1.5f * pattern[j].up);
      EXPECT_FLOAT_EQ(cold, 1.0f);
    } else if (pattern[j].dy < 0) {
      EXPECT_FLOAT_EQ(hot, 1.0f - 0.6f * pattern[j].down);  // held back: 1 / 2.5 straight down
      EXPECT_FLOAT_EQ(cold, 1.0f + 0.1f * pattern[j].down);
    } else {
      EXPECT_FLOAT_EQ(hot, 1.0f);
      EXPECT_FLOAT_EQ(cold, 1.0f);
    }
    EXPECT_FLOAT_EQ(t.repel_base[j], w);  // buoyant mode: repulsion carries the weight alone
  }
}

TEST(ModelTablesTest, BuoyantModeLeavesRepulsionUnbiasedWhereMultiplyAmplifiesIt) {
  ModelParams buoyant;
  buoyant.rise_bias = 1.5;
  ModelParams multiply = buoyant;
  multiply.bias_mode = BiasMode::kMultiply;
  const ModelTables b = ModelTables::Build(buoyant);
  const ModelTables m = ModelTables::Build(multiply);
  const int straight_up = [] {
    for (int j = 0; j < kSampleCount; ++j) {
      const SampleVector& s = SamplePattern()[j];
      if (s.dx == 0 && s.dy == 1 && s.dz == 0) return j;
    }
    return -1;
  }();
  ASSERT_GE(straight_up, 0);
  const float hot_repel_buoyant = b.repel_base[straight_up] + b.repel_slope[straight_up];
  const float hot_repel_multiply = m.repel_base[straight_up] + m.repel_slope[straight_up];
  EXPECT_FLOAT_EQ(hot_repel_buoyant, 1.0f);
  EXPECT_FLOAT_EQ(hot_repel_multiply, 2.5f);  // dense smoke above pushes a hot particle down
}

TEST(ModelTablesTest, SampleLevelsSelectSampleCount) {
  ModelParams p;
  p.sample_levels = 2;
  EXPECT_EQ(ModelTables::Build(p).sample_count, 40);
}

}  // namespace
}  // namespace smoke::sim
