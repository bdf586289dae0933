#include "server/sim/simulation.h"

#include <algorithm>
#include <numeric>

#include "gtest/gtest.h"
#include "server/sim/vertical_profile.h"
#include "tests/sim/sim_test_util.h"
#include "tests/support/status_matchers.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::AddOpening;
using ::smoke::testing::SmallFireScenario;
using ::smoke::testing::StatusIs;

std::vector<double> Profile(const Simulation& sim) {
  std::vector<uint32_t> counts;
  EXPECT_TRUE(sim.solver().ReadDensity(&counts).ok());
  return VerticalProfile(sim.cells(), counts);
}

class SimulationTest : public ::testing::TestWithParam<smoke::v1::Backend> {};

// The paper's headline behaviour: in a closed room with a fire the smoke reaches the ceiling
// first, and the layer then descends, filling the room from the top down.
TEST_P(SimulationTest, ClosedRoomFillsFromTheCeilingDown) {
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim,
                             Simulation::Create(SmallFireScenario(GetParam())));
  const double h = sim->cells().cell_size_m();
  const double threshold = kLayerThresholdOfTarget * sim->params().target_particles_per_cell;
  auto mean = [](const std::vector<double>& p, size_t begin, size_t end) {
    return std::accumulate(p.begin() + static_cast<std::ptrdiff_t>(begin),
                           p.begin() + static_cast<std::ptrdiff_t>(end), 0.0) /
           static_cast<double>(end - begin);
  };

  // Smoke reaches the ceiling first: after 6 s the top three cell layers hold far more than the
  // five above the floor (the plume is inside the horizontal mean, so those are not empty).
  ASSERT_TRUE(sim->RunUntil(6.0).ok());
  const std::vector<double> early = Profile(*sim);
  const size_t n = early.size();
  EXPECT_GT(mean(early, n - 3, n), 2.0 * mean(early, 0, 5));

  // Then the layer descends: its interface never rises and ends well down the room, while the
  // air near the floor stays clearer than the layer.
  std::vector<double> heights;
  for (double t : {8.0, 12.0, 16.0, 20.0}) {
    ASSERT_TRUE(sim->RunUntil(t).ok());
    heights.push_back(LayerHeight(Profile(*sim), h, threshold));
  }
  for (size_t i = 1; i < heights.size(); ++i) {
    EXPECT_LE(heights[i], heights[i - 1] + h) << "the layer must not rise, t index " << i;
  }
  EXPECT_GT(heights.front(), 1.0);
  EXPECT_LT(heights.back(), heights.front() - 0.3);
  const std::vector<double> late = Profile(*sim);
  EXPECT_LT(mean(late, 0, 3), 0.5 * mean(late, n - 5, n));
}

TEST_P(SimulationTest, TimedEventsIgniteExtinguishAndOpen) {
  smoke::v1::Scenario s = SmallFireScenario(GetParam());
  s.mutable_fires(0)->set_ignited(false);
  AddOpening(s.mutable_room(), "door", smoke::v1::WALL_X_MAX, 0.5, 1.5, 0.0, 1.5, false);
  auto add_event = [&](double t) {
    smoke::v1::Event* e = s.add_events();
    e->set_time_s(t);
    return e;
  };
  add_event(1.0)->mutable_ignite_fire()->set_fire("burner");
  add_event(4.0)->mutable_extinguish_fire()->set_fire("burner");
  smoke::v1::SetOpening* open = add_event(5.0)->mutable_set_opening();
  open->set_opening("door");
  open->set_open(true);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));

  ASSERT_TRUE(sim->RunUntil(0.95).ok());
  EXPECT_EQ(sim->counters().emitted, 0);
  ASSERT_TRUE(sim->RunUntil(4.0).ok());
  const int64_t emitted = sim->counters().emitted;
  EXPECT_NEAR(static_cast<double>(emitted), 3.0 * 1500.0, 1500.0 * 0.05 + 1);
  EXPECT_EQ(sim->counters().exited, 0);
  ASSERT_TRUE(sim->RunUntil(5.0).ok());
  EXPECT_EQ(sim->counters().emitted, emitted);  // extinguished
  ASSERT_TRUE(sim->RunUntil(30.0).ok());
  const SimCounters c = sim->counters();
  EXPECT_GT(c.exited, emitted / 10);  // the open door vents the room
  EXPECT_EQ(c.alive + c.exited, c.emitted);
}

TEST_P(SimulationTest, SameSeedReplaysExactlyAndAnotherSeedDiffers) {
  auto run = [&](uint64_t seed) {
    smoke::v1::Scenario s = SmallFireScenario(GetParam());
    s.mutable_settings()->set_seed(seed);
    absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(s);
    EXPECT_TRUE(sim.ok()) << sim.status();
    EXPECT_TRUE((*sim)->RunUntil(3.0).ok());
    ParticleSet p;
    EXPECT_TRUE((*sim)->solver().ReadParticles(&p).ok());
    return p;
  };
  const ParticleSet a = run(11);
  const ParticleSet b = run(11);
  const ParticleSet c = run(12);
  ASSERT_GT(a.size(), 1000u);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.heat, b.heat);
  EXPECT_EQ(a.id, b.id);
  EXPECT_NE(a.x, c.x);
}

TEST_P(SimulationTest, BudgetCapsTheRoomAndCountsRefusals) {
  smoke::v1::Scenario s = SmallFireScenario(GetParam());
  s.mutable_settings()->set_particle_budget(2000);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  ASSERT_TRUE(sim->RunUntil(3.0).ok());
  const SimCounters c = sim->counters();
  EXPECT_EQ(c.alive, 2000);
  EXPECT_EQ(c.emitted, 2000);
  EXPECT_EQ(c.emitted + c.refused, 4500);
}

TEST_P(SimulationTest, QuietRoomSkipsTheSolver) {
  smoke::v1::Scenario s = SmallFireScenario(GetParam());
  s.mutable_fires(0)->set_ignited(false);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  ASSERT_TRUE(sim->RunUntil(100.0).ok());
  EXPECT_EQ(sim->step_index(), 2000u);
  EXPECT_EQ(sim->counters().alive, 0);
  EXPECT_THAT(sim->IgniteFire("nope"), StatusIs(absl::StatusCode::kNotFound, "nope"));
  EXPECT_THAT(sim->SetOpening("nope", true), StatusIs(absl::StatusCode::kNotFound, "nope"));
}

TEST(SimulationCreateTest, GpuBackendIsUnavailableInThisBuild) {
  EXPECT_THAT(Simulation::Create(SmallFireScenario(smoke::v1::BACKEND_GPU)),
              StatusIs(absl::StatusCode::kUnavailable, "gpu"));
}

TEST(SimulationCreateTest, BadSettingsNameTheirField) {
  smoke::v1::Scenario s = SmallFireScenario(smoke::v1::BACKEND_CPU);
  s.mutable_settings()->set_dt_s(-1.0);
  EXPECT_THAT(Simulation::Create(s),
              StatusIs(absl::StatusCode::kInvalidArgument, "settings.dt_s"));
}

INSTANTIATE_TEST_SUITE_P(AllBackends, SimulationTest,
                         ::testing::Values(smoke::v1::BACKEND_REFERENCE, smoke::v1::BACKEND_CPU),
                         [](const ::testing::TestParamInfo<smoke::v1::Backend>& param_info) {
                           return param_info.param == smoke::v1::BACKEND_REFERENCE ? "reference"
                                                                             : "cpu";
                         });

}  // namespace
}  // namespace smoke::sim
