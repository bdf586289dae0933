#include "server/sim/emitter.h"

#include <algorithm>

#include "gtest/gtest.h"
#include "tests/sim/sim_test_util.h"
#include "tests/support/status_matchers.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::AddFire;
using ::smoke::testing::MakeRoom;
using ::smoke::testing::StatusIs;

class EmitterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<CellMap> map = CellMap::Build(MakeRoom(2.0, 2.0, 2.0, 0.1));
    ASSERT_TRUE(map.ok());
    cells_ = std::make_unique<CellMap>(*std::move(map));
    AddFire(&scenario_, "a", 1.0, 0.0, 1.0, 0.25, 1000.0, true);
    AddFire(&scenario_, "b", 0.5, 0.0, 0.5, 0.04, 130.0, false);
  }
  std::unique_ptr<CellMap> cells_;
  smoke::v1::Scenario scenario_;
};

TEST_F(EmitterTest, EmitsRateTimesDtOnTheBurnerWithSerialIds) {
  Emitter emitter(*cells_, 1, scenario_.fires());
  ParticleSet out;
  emitter.Emit(0, 0.05, 1'000'000, &out);
  ASSERT_EQ(out.size(), 50u);
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out.id[i], i);
    EXPECT_EQ(out.heat[i], 1.0f);
    EXPECT_GE(out.x[i], 0.75f);
    EXPECT_LE(out.x[i], 1.25f);
    EXPECT_GE(out.z[i], 0.75f);
    EXPECT_LE(out.z[i], 1.25f);
    EXPECT_GE(out.y[i], 0.0f);
    EXPECT_LT(out.y[i], 0.05f);
    EXPECT_EQ(cells_->TypeAt(out.x[i], out.y[i], out.z[i]), CellType::kFree);
  }
}

TEST_F(EmitterTest, ABirthColumnSpreadsTheBirthsUniformlyUpThePlume) {
  Emitter emitter(*cells_, 1, scenario_.fires());
  emitter.SetSource(0, 20000.0, true, {.column_m = 1.45});  // births over y in [0, 1.5)
  ParticleSet out;
  emitter.Emit(0, 0.05, 1'000'000, &out);
  ASSERT_EQ(out.size(), 1000u);
  int upper_half = 0;
  float top = 0.0f;
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_GE(out.x[i], 0.75f);
    EXPECT_LE(out.x[i], 1.25f);
    EXPECT_GE(out.y[i], 0.0f);
    EXPECT_LT(out.y[i], 1.5f);
    upper_half += out.y[i] >= 0.75f;
    top = std::max(top, out.y[i]);
  }
  EXPECT_NEAR(upper_half, 500, 60) << "uniform over the column (3 sigma ~ 47)";
  EXPECT_GT(top, 1.45f);
  // The plan carries the column, so every backend realises the same births.
  EmissionPlan plan;
  emitter.Plan(1, 0.05, 1'000'000, &plan);
  ASSERT_EQ(plan.bursts.size(), 1u);
  EXPECT_EQ(plan.bursts[0].column_m, 1.45f);
}

// A layer burst above the interface and the plume's share in the column below it, from two
// hash streams; the shares add up exactly over steps.
TEST_F(EmitterTest, PlumeShareGoesToTheColumnBelowTheLayer) {
  Emitter emitter(*cells_, 1, scenario_.fires());
  // Layer from y = 1.0 (column_base 1.0) over [1.0, 1.5); a fifth of the births below it.
  emitter.SetSource(0, 20000.0, true,
                    {.column_m = 0.45, .column_base_m = 1.0, .plume_fraction = 0.2});
  int64_t plume = 0, layer = 0;
  for (uint64_t step = 0; step < 7; ++step) {
    EmissionPlan plan;
    emitter.Plan(step, 0.05, 1'000'000, &plan);
    ASSERT_EQ(plan.bursts.size(), 2u);
    const EmissionPlan::Burst& low = plan.bursts[0];
    const EmissionPlan::Burst& high = plan.bursts[1];
    EXPECT_EQ(low.fire, 0u);
    EXPECT_EQ(high.fire, 0u);
    EXPECT_EQ(low.stream, kPlumeStreamBit);
    EXPECT_EQ(high.stream, 0u);
    EXPECT_EQ(high.first_id, low.first_id + low.count);
    ParticleSet out;
    AppendBirths(plan, *cells_, &out);
    for (size_t i = 0; i < out.size(); ++i) {
      const bool in_low = i < low.count;
      EXPECT_GE(out.y[i], in_low ? 0.0f : 1.0f) << i;
      EXPECT_LT(out.y[i], in_low ? 1.0f : 1.5f) << i;
    }
    plume += low.count;
    layer += high.count;
  }
  EXPECT_EQ(plume + layer, 7000);
  EXPECT_EQ(plume, 1400);  // floor(0.2 * 7000): exact, no carry
}

TEST_F(EmitterTest, FractionsCarryOverSoTheLongRunRateIsExact) {
  ASSERT_TRUE(Emitter(*cells_, 1, scenario_.fires()).Ignite("b").ok());
  Emitter emitter(*cells_, 1, scenario_.fires());
  ASSERT_TRUE(emitter.Extinguish("a").ok());
  ASSERT_TRUE(emitter.Ignite("b").ok());
  ParticleSet out;
  int64_t total = 0;
  for (uint64_t step = 0; step < 200; ++step) {  // 10 s at 130 particles/s
    emitter.Emit(step, 0.05, 1'000'000, &out);
    total += static_cast<int64_t>(out.size());
  }
  EXPECT_EQ(total, 1300);
  EXPECT_EQ(emitter.emitted(), 1300);
}

TEST_F(EmitterTest, SameSeedSameParticlesOtherSeedOthers) {
  Emitter a(*cells_, 42, scenario_.fires());
  Emitter b(*cells_, 42, scenario_.fires());
  Emitter c(*cells_, 43, scenario_.fires());
  ParticleSet pa, pb, pc;
  a.Emit(5, 0.05, 1000, &pa);
  b.Emit(5, 0.05, 1000, &pb);
  c.Emit(5, 0.05, 1000, &pc);
  EXPECT_EQ(pa.x, pb.x);
  EXPECT_EQ(pa.z, pb.z);
  EXPECT_NE(pa.x, pc.x);
}

TEST_F(EmitterTest, BudgetPausesEmissionAndCountsWhatItRefused) {
  Emitter emitter(*cells_, 1, scenario_.fires());
  ParticleSet out;
  emitter.Emit(0, 0.05, 20, &out);
  EXPECT_EQ(out.size(), 20u);
  EXPECT_EQ(emitter.refused(), 30);
  emitter.Emit(1, 0.05, 0, &out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(emitter.refused(), 80);
  EXPECT_EQ(emitter.emitted(), 20);
}

TEST_F(EmitterTest, ControlsCheckNamesAndRates) {
  Emitter emitter(*cells_, 1, scenario_.fires());
  EXPECT_THAT(emitter.Ignite("nope"), StatusIs(absl::StatusCode::kNotFound, "nope"));
  EXPECT_THAT(emitter.SetRate("a", -1.0),
              StatusIs(absl::StatusCode::kInvalidArgument, "emission_particles_per_s"));
  EXPECT_THAT(emitter.SetRate("a", NAN), StatusIs(absl::StatusCode::kInvalidArgument, ""));
  EXPECT_TRUE(emitter.any_burning());
  ASSERT_TRUE(emitter.Extinguish("a").ok());
  EXPECT_FALSE(emitter.any_burning());
  ParticleSet out;
  emitter.Emit(0, 0.05, 1000, &out);
  EXPECT_TRUE(out.empty());
}

TEST_F(EmitterTest, PlanNamesEachBurstsFireCountAndIdsAndPlaceBirthRealisesIt) {
  Emitter planner(*cells_, 3, scenario_.fires());
  Emitter emitter(*cells_, 3, scenario_.fires());
  ASSERT_TRUE(planner.Ignite("b").ok());
  ASSERT_TRUE(emitter.Ignite("b").ok());
  EmissionPlan plan;
  planner.Plan(4, 0.05, 60, &plan);  // 50 + 6 owed, 60 allowed: both fit
  EXPECT_EQ(plan.seed, 3u);
  EXPECT_EQ(plan.step, 4u);
  ASSERT_EQ(plan.bursts.size(), 2u);
  EXPECT_EQ(plan.bursts[0].fire, 0u);
  EXPECT_EQ(plan.bursts[0].count, 50u);
  EXPECT_EQ(plan.bursts[0].first_id, 0u);
  EXPECT_EQ(plan.bursts[1].fire, 1u);
  EXPECT_EQ(plan.bursts[1].count, 6u);
  EXPECT_EQ(plan.bursts[1].first_id, 50u);
  EXPECT_EQ(plan.total(), 56);
  ParticleSet placed, emitted;
  AppendBirths(plan, *cells_, &placed);
  emitter.Emit(4, 0.05, 60, &emitted);
  EXPECT_EQ(placed.x, emitted.x);
  EXPECT_EQ(placed.y, emitted.y);
  EXPECT_EQ(placed.z, emitted.z);
  EXPECT_EQ(placed.id, emitted.id);
  const BirthPosition third = PlaceBirth(plan.bursts[1], 3, 4, 2, *cells_);
  EXPECT_EQ(third.x_m, emitted.x[52]);
  EXPECT_EQ(third.y_m, emitted.y[52]);
  EXPECT_EQ(third.z_m, emitted.z[52]);
}

TEST_F(EmitterTest, ABurnerOverhangingTheWallEmitsItsOutsideDrawsFromItsCentre) {
  smoke::v1::Scenario s;
  AddFire(&s, "corner", 0.05, 0.0, 0.05, 0.36, 2000.0, true);  // three quarters outside
  Emitter emitter(*cells_, 1, s.fires());
  ParticleSet out;
  emitter.Emit(0, 0.05, 1'000'000, &out);
  ASSERT_EQ(out.size(), 100u);
  size_t at_centre = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(cells_->TypeAt(out.x[i], out.y[i], out.z[i]), CellType::kFree);
    at_centre += out.x[i] == 0.05f && out.y[i] == 0.025f && out.z[i] == 0.05f;
  }
  EXPECT_GT(at_centre, 50u);
  EXPECT_LT(at_centre, 100u);
}

}  // namespace
}  // namespace smoke::sim
