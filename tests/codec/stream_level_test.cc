#include "codec/stream_level.h"

#include <cstdint>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/codec/codec_test_data.h"
#include "tests/support/status_matchers.h"

namespace smoke::codec {
namespace {

using ::smoke::codec::testing::MakeGrid;
using ::smoke::codec::testing::MakeParticles;
using ::smoke::codec::testing::SyntheticGrid;
using ::smoke::codec::testing::SyntheticParticles;
using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;

const AxisBox kRoom{{0.0, 0.0, 0.0}, {4.0, 3.0, 4.0}};

// The full setting: grid at lod 0, 10k particles on the 1 cm lattice, 8-bit heat.
FrameEncoderOptions Full() {
  FrameEncoderOptions o;
  o.particles.budget = 10000;
  o.particles.max_position_error_m = 0.0099;
  return o;
}

EstimateInputs ClosedRoom() {  // 32 x 24 x 32 cells, 70k particles, 10 Hz
  EstimateInputs in;
  in.nx = 32;
  in.ny = 24;
  in.nz = 32;
  in.bounds = kRoom;
  in.alive = 70000;
  in.rate_hz = 10.0;
  return in;
}

TEST(StreamLevelTest, BudgetsSnapDownToTheirClass) {
  EXPECT_EQ(BudgetClassKbitS(0), kDefaultBudgetKbitS);
  EXPECT_EQ(BudgetClassKbitS(1), 250u);
  EXPECT_EQ(BudgetClassKbitS(999), 500u);
  EXPECT_EQ(BudgetClassKbitS(1000), 1000u);
  EXPECT_EQ(BudgetClassKbitS(1999), 1000u);
  EXPECT_EQ(BudgetClassKbitS(4000), 4000u);
  EXPECT_EQ(BudgetClassKbitS(4'000'000'000u), 16000u);
}

TEST(StreamLevelTest, LevelsCapTheRequestAndNeverAddToIt) {
  const FrameEncoderOptions full = Full();
  const FrameEncoderOptions top = ApplyLevel(full, kTopLevel, kRoom);
  EXPECT_EQ(top.grid.lod, 0);
  EXPECT_EQ(top.particles.budget, 10000u);
  EXPECT_EQ(top.particle_every, 1);
  EXPECT_EQ(top.particles.heat_bits, 8);
  const FrameEncoderOptions low = ApplyLevel(full, 0, kRoom);
  EXPECT_EQ(low.grid.lod, 2);
  EXPECT_EQ(low.particles.budget, 1000u);
  EXPECT_EQ(low.particle_every, 4);
  EXPECT_EQ(low.particles.heat_bits, 3);
  EXPECT_DOUBLE_EQ(low.particles.max_position_error_m, 0.02);

  FrameEncoderOptions modest;  // asks for less than any level gives
  modest.grid.lod = 2;
  modest.particles.budget = 100;
  modest.particles.heat_bits = 2;
  modest.particles.position_bits = 4;  // 4 m in 15 steps: 13 cm per axis, coarser than 2 cm
  for (int level = 0; level <= kTopLevel; ++level) {
    const FrameEncoderOptions o = ApplyLevel(modest, level, kRoom);
    EXPECT_EQ(o.grid.lod, 2) << level;
    EXPECT_EQ(o.particles.budget, 100u) << level;
    EXPECT_EQ(o.particles.heat_bits, 2) << level;
    EXPECT_EQ(o.particles.max_position_error_m, 0.0) << level;
  }
}

TEST(StreamLevelTest, EstimatesGrowUpTheLadder) {
  double previous = 0.0;
  for (int level = 0; level <= kTopLevel; ++level) {
    const double kbit_s = EstimateKbitS(ApplyLevel(Full(), level, kRoom), ClosedRoom());
    EXPECT_GT(kbit_s, previous) << "level " << level;
    previous = kbit_s;
  }
}

TEST(StreamLevelTest, FieldsCountInTheEstimate) {
  EstimateInputs fields = ClosedRoom();
  fields.particles = false;
  fields.grid = false;
  const double none = EstimateKbitS(Full(), fields);
  fields.fields = 2;
  const double both = EstimateKbitS(Full(), fields);
  // Both fields at lod 0 over 24,576 cells, 14 bits a cell at 10 Hz: about 3.4 Mbit/s.
  EXPECT_NEAR(both - none, 2 * 7.0 * 24576 * 10.0 / 1000.0, 1e-6);
  FrameEncoderOptions coarse = Full();
  coarse.grid.lod = 1;
  EXPECT_LT(EstimateKbitS(coarse, fields), both / 4.0);
}

TEST(StreamLevelTest, FirstGuessFollowsTheBudget) {
  StreamLevelController low(250);
  StreamLevelController high(4000);
  low.Start(Full(), ClosedRoom());
  high.Start(Full(), ClosedRoom());
  EXPECT_LT(low.level(), high.level());
  EstimateInputs tiny = ClosedRoom();  // an 8^3 room with 500 particles fits at the top
  tiny.nx = tiny.ny = tiny.nz = 8;
  tiny.alive = 500;
  StreamLevelController small(1000);
  small.Start(Full(), tiny);
  EXPECT_EQ(small.level(), kTopLevel);
}

TEST(StreamLevelTest, OverBudgetStepsDownAndIsNotRetriedAtOnce) {
  StreamLevelController c(1000);
  EstimateInputs tiny = ClosedRoom();
  tiny.nx = tiny.ny = tiny.nz = 8;
  tiny.alive = 500;
  c.Start(Full(), tiny);
  ASSERT_EQ(c.level(), kTopLevel);
  // 20 kB frames at 10 Hz: 1600 kbit/s, over the budget: one level down after a window.
  for (int f = 0; f < StreamLevelController::kWindowFrames - 1; ++f) {
    EXPECT_FALSE(c.Observe(20000, 0.1));
  }
  EXPECT_TRUE(c.Observe(20000, 0.1));
  EXPECT_EQ(c.level(), kTopLevel - 1);
  EXPECT_NEAR(c.measured_kbit_s(), 1600.0, 1e-6);
  // Far under the budget now, but the level above was just over it: held.
  for (int f = 0; f < StreamLevelController::kWindowFrames; ++f) c.Observe(1000, 0.1);
  EXPECT_EQ(c.level(), kTopLevel - 1);
  // Frames without a time step (the first frame, a reset) do not count.
  EXPECT_FALSE(c.Observe(1'000'000, 0.0));
  EXPECT_FALSE(c.Observe(1'000'000, -1.0));
}

TEST(StreamLevelTest, UnderBudgetStepsUpWhenTheNextLevelIsExpectedToFit) {
  StreamLevelController c(2000);
  c.Start(Full(), ClosedRoom());
  const int start = c.level();
  ASSERT_LT(start, kTopLevel);
  for (int f = 0; f < StreamLevelController::kWindowFrames; ++f) c.Observe(100, 0.1);
  EXPECT_EQ(c.level(), start + 1);
}

TEST(StreamLevelTest, ParticlesSkipTheFramesBetweenTheirRate) {
  FrameEncoderOptions options;
  options.keyframe_interval = 10;
  options.particle_every = 3;
  absl::StatusOr<FrameEncoder> encoder = FrameEncoder::Create(options);
  ASSERT_THAT(encoder.status(), IsOk());
  const SyntheticGrid grid = MakeGrid(16, 16, 16, 0, 1);
  const SyntheticParticles particles = MakeParticles(300, 2);
  const GridInput g = grid.input();
  const ParticleInput p = particles.input();
  FrameDecoder decoder;
  DecodedFrame decoded;
  std::vector<bool> with_particles;
  for (uint64_t tick = 0; tick < 12; ++tick) {
    FrameInput in;
    in.tick = tick;
    in.grid = &g;
    in.particles = &p;
    smoke::v1::Frame frame;
    ASSERT_THAT(encoder->Encode(in, &frame), IsOk());
    ASSERT_THAT(decoder.Decode(frame, &decoded), IsOk()) << tick;
    EXPECT_TRUE(frame.has_grid());
    with_particles.push_back(frame.has_particles());
  }
  // Frames 0..9 from the keyframe at 0, then the keyframe at 10.
  EXPECT_THAT(with_particles, ::testing::ElementsAre(true, false, false, true, false, false, true,
                                                     false, false, true, true, false));
  options.particle_every = 0;
  EXPECT_THAT(FrameEncoder::Create(options).status(),
              StatusIs(absl::StatusCode::kInvalidArgument, "particle_every"));
}

}  // namespace
}  // namespace smoke::codec
