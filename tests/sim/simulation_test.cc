#include "server/sim/simulation.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "gtest/gtest.h"
#include "server/physics/fire_spec.h"
#include "server/physics/hrr_curve.h"
#include "server/physics/plume.h"
#include "server/physics/smoke_source.h"
#include "server/sim/vertical_profile.h"
#include "tests/sim/sim_test_util.h"
#include "tests/support/status_matchers.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::AddFire;
using ::smoke::testing::AddOpening;
using ::smoke::testing::IsOk;
using ::smoke::testing::SmallFireScenario;
using ::smoke::testing::SmallPhysicalFireScenario;
using ::smoke::testing::StatusIs;

// The ledger records birth temperatures in quarter kelvins (simulation.h).
float QuarterKelvin(double rise_k) { return static_cast<float>(std::round(4.0 * rise_k) / 4.0); }

std::vector<double> Profile(const Simulation& sim) {
  std::vector<uint32_t> counts;
  EXPECT_TRUE(sim.solver().ReadDensity(&counts).ok());
  return VerticalProfile(sim.cells(), counts);
}

class SimulationTest : public ::testing::TestWithParam<smoke::v1::Backend> {};

// The paper's headline behaviour: in a closed room with a fire the smoke reaches the ceiling
// first, and the layer then descends, filling the room from the top down.
TEST_P(SimulationTest, ClosedRoomFillsFromTheCeilingDown) {
  // 750 particles/s fill the 6,000 cells to 2.5 particles per cell in 20 s: below the default
  // rho0 of 4, so a layer and clearer air under it can both exist.
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim,
                             Simulation::Create(SmallFireScenario(GetParam(), 750.0)));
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

// The paper's model as written (MODEL_PRESET_PAPER): hot young particles rise from the source,
// the smoke reaches the ceiling and fills the room from the top down.
TEST_P(SimulationTest, PaperModelRisesReachesTheCeilingAndFillsTheRoomFromTheTopDown) {
  smoke::v1::Scenario scenario = SmallFireScenario(GetParam(), 750.0);
  scenario.mutable_settings()->set_model_preset(smoke::v1::MODEL_PRESET_PAPER);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(scenario));
  ASSERT_EQ(sim->params().target_particles_per_cell, 5.0);
  ASSERT_FALSE(sim->cells().has_compression_flow());
  auto mean = [](const std::vector<double>& p, size_t begin, size_t end) {
    return std::accumulate(p.begin() + static_cast<std::ptrdiff_t>(begin),
                           p.begin() + static_cast<std::ptrdiff_t>(end), 0.0) /
           static_cast<double>(end - begin);
  };
  // Hot young particles rise: after 3 s the particles hotter than 0.99 (younger than ~4 s at
  // the default heat decay) stand well above the source on the floor.
  ASSERT_TRUE(sim->RunUntil(3.0).ok());
  ParticleSet p;
  ASSERT_TRUE(sim->solver().ReadParticles(&p).ok());
  double hot_y = 0.0;
  int hot = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.heat[i] < 0.99f) continue;
    hot_y += static_cast<double>(p.y[i]);
    ++hot;
  }
  ASSERT_GT(hot, 100);
  EXPECT_GT(hot_y / hot, 0.5);
  // The smoke reaches the ceiling first: the top rows hold far more than those over the floor.
  ASSERT_TRUE(sim->RunUntil(8.0).ok());
  const std::vector<double> early = Profile(*sim);
  const size_t n = early.size();
  EXPECT_GT(mean(early, n - 3, n), 2.0 * mean(early, 0, 3));
  // Then it fills the room down to the floor: at 60 s every cell layer off the walls holds
  // smoke. (Not a
  // uniform cloud: with walls read as full and equal sample weights the formula packs the
  // second cell layer under the ceiling and grows alternating rows, docs/model.md; the
  // physical preset exists for that.)
  ASSERT_TRUE(sim->RunUntil(60.0).ok());
  const std::vector<double> late = Profile(*sim);
  const double room = mean(late, 0, n);
  ASSERT_GT(room, 5.0);
  // (The rows against the floor and the ceiling stay thin: a full wall repels like dense smoke.)
  for (size_t j = 1; j + 1 < n; ++j) EXPECT_GT(late[j], 0.1 * room) << "cell layer " << j;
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
  EXPECT_EQ(sim->step_index(), static_cast<uint64_t>(std::llround(100.0 / sim->params().dt_s)));
  EXPECT_EQ(sim->counters().alive, 0);
  EXPECT_THAT(sim->IgniteFire("nope"), StatusIs(absl::StatusCode::kNotFound, "nope"));
  EXPECT_THAT(sim->SetOpening("nope", true), StatusIs(absl::StatusCode::kNotFound, "nope"));
}

// Fire physics. The rooms are 1.5 m cubes on 0.125 m cells (sim_test_util.h) and the runs a few
// simulated seconds, so that each test stays well under a second.

// Soot per kJ released with the default fuel (kg/kJ): y_s / dHc.
double DefaultSootKgPerKj() {
  return physics::kDefaultSootYieldKgPerKg / physics::kDefaultHeatOfCombustionKjPerKg;
}

FireReading OnlyFire(const Simulation& sim) {
  const std::vector<FireReading> fires = sim.fires();
  EXPECT_EQ(fires.size(), 1u);
  return fires.empty() ? FireReading() : fires.front();
}

class SimulationFireTest : public ::testing::TestWithParam<smoke::v1::Backend> {};

TEST_P(SimulationFireTest, ClosedRoomKeepsEveryKilogramOfSoot) {
  // 30 kW reached over 1 s: the HRR integral to 4 s is 30 * 1 / 2 + 30 * 3 = 105 kJ (the
  // steps' midpoint rule is exact on each linear piece, and the kink is on a step boundary).
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim,
                             Simulation::Create(SmallPhysicalFireScenario(GetParam(), 30.0, 1.0)));
  ASSERT_THAT(sim->RunUntil(4.0), IsOk());
  const SootBudget& soot = sim->soot();
  const double expected_kg = 105.0 * DefaultSootKgPerKj();
  EXPECT_NEAR(soot.produced_kg, expected_kg, 1e-9 * expected_kg);
  EXPECT_NEAR(soot.in_room_kg, soot.produced_kg, 1e-9 * soot.produced_kg);
  EXPECT_EQ(soot.exited_kg, 0.0);
  const SimCounters c = sim->counters();
  EXPECT_EQ(c.exited, 0);
  ASSERT_GT(c.alive, 1000);
  // The pool is shared equally by the particles alive.
  EXPECT_NEAR(sim->soot_per_particle_kg() * static_cast<double>(c.alive), soot.in_room_kg,
              1e-12 * soot.in_room_kg);
}

TEST_P(SimulationFireTest, OpenDoorTakesItsShareOfTheSootOut) {
  smoke::v1::Scenario s = SmallPhysicalFireScenario(GetParam(), 60.0);
  // Full height, 0.5 m wide, in the x = 1.5 m wall.
  AddOpening(s.mutable_room(), "door", smoke::v1::WALL_X_MAX, 0.5, 1.0, 0.0, 1.5, true);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  ASSERT_THAT(sim->RunUntil(5.0), IsOk());
  const SootBudget& soot = sim->soot();
  const SimCounters c = sim->counters();
  ASSERT_GT(c.exited, 0);
  EXPECT_GT(soot.exited_kg, 0.0);
  EXPECT_GT(soot.in_room_kg, 0.0);
  EXPECT_NEAR(soot.in_room_kg + soot.exited_kg, soot.produced_kg, 1e-9 * soot.produced_kg);
  EXPECT_NEAR(soot.produced_kg, 60.0 * 5.0 * DefaultSootKgPerKj(), 1e-9 * soot.produced_kg);
  EXPECT_EQ(c.alive + c.exited, c.emitted);
  EXPECT_NEAR(sim->soot_per_particle_kg() * static_cast<double>(c.alive), soot.in_room_kg,
              1e-12 * soot.in_room_kg);
}

INSTANTIATE_TEST_SUITE_P(AllBackends, SimulationFireTest,
                         ::testing::Values(smoke::v1::BACKEND_REFERENCE, smoke::v1::BACKEND_CPU),
                         [](const ::testing::TestParamInfo<smoke::v1::Backend>& param_info) {
                           return param_info.param == smoke::v1::BACKEND_REFERENCE ? "reference"
                                                                                   : "cpu";
                         });

TEST(SimulationFirePhysicsTest, DoorOutflowStaysWithinTheStepLengthBudget) {
  // A fast model (4.8 m/s per unit of sample length) leaves about two cells of the 16-cell step
  // budget; a 500 kW fire's door flow (over 2 m/s at the head) would take more.
  smoke::v1::Scenario s = SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 500.0);
  AddOpening(s.mutable_room(), "door", smoke::v1::WALL_X_MAX, 0.5, 1.0, 0.0, 1.5, true);
  s.mutable_settings()->set_speed_scale_m_per_s(4.8);
  SMOKE_ASSERT_OK_AND_ASSIGN(const ModelParams params, ModelParams::FromSettings(s.settings()));
  const double h = 0.125;
  const double model_cells = params.MaxStepCells(h);
  ASSERT_GT(model_cells, 13.0);
  ASSERT_LT(model_cells, 15.0);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  const CellMap& cells = sim->cells();
  ASSERT_TRUE(cells.has_outflow());
  ASSERT_TRUE(cells.has_ceiling_jet());
  const double dt = params.dt_s;
  const double cap = (ModelParams::kMaxStepCells - model_cells - 1.0) * h / dt;
  // The vent flow starts once the layer has come down to the door's head and grows as it comes
  // further (0.5 s re-reads): run until it reaches the cap.
  double outflow = 0.0;
  double jet = 0.0;
  for (double t = 0.5; t <= 60.0 && outflow < cap - 1e-5; t += 0.5) {
    ASSERT_THAT(sim->RunUntil(t), IsOk());
    outflow = 0.0;
    jet = 0.0;
    for (int64_t index = 0; index < cells.padded_cells(); ++index) {
      for (int a = 0; a < 3; ++a) {
        outflow =
            std::max(outflow, static_cast<double>(std::fabs(cells.OutflowVelocity(index)[a])));
      }
      for (int a = 0; a < 2; ++a) {
        jet = std::max(jet, static_cast<double>(std::fabs(cells.CeilingJetVelocity(index)[a])));
      }
    }
  }
  ASSERT_GT(cells.vent_flux_m3_per_s(), 0.0);
  EXPECT_NEAR(outflow, cap, 1e-5) << "the vent flow is over the cap at the door";
  EXPECT_LE(model_cells + (outflow + jet) * dt / h, ModelParams::kMaxStepCells + 1e-6);
}

TEST(SimulationFirePhysicsTest, EmissionFollowsThePlume) {
  SMOKE_ASSERT_OK_AND_ASSIGN(
      std::unique_ptr<Simulation> sim,
      Simulation::Create(SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 30.0)));
  const double h = sim->cells().cell_size_m();
  const double rho0 = sim->params().target_particles_per_cell;
  const double dt = sim->params().dt_s;
  // Before the first step the plumes entrain up to the ceiling.
  EXPECT_DOUBLE_EQ(sim->interface_height_m(), 1.5);
  ASSERT_THAT(sim->Step(), IsOk());
  FireReading first = OnlyFire(*sim);
  EXPECT_NEAR(first.production.mass_flow_kg_per_s,
              physics::PlumeMassFlowKgPerS(physics::ConvectiveHrrKw(30.0), 1.5), 1e-12);

  double planned = first.emission_particles_per_s * dt;
  for (int step = 1; step < 40; ++step) {
    ASSERT_THAT(sim->Step(), IsOk());
    const FireReading f = OnlyFire(*sim);
    SCOPED_TRACE(sim->time_s());
    EXPECT_EQ(f.name, "burner");
    EXPECT_TRUE(f.physical);
    EXPECT_TRUE(f.burning);
    EXPECT_DOUBLE_EQ(f.hrr_kw, 30.0);
    EXPECT_NEAR(f.emission_particles_per_s, f.production.volume_flow_m3_per_s * rho0 / (h * h * h),
                1e-9 * f.emission_particles_per_s);
    // The production is the plume's at the interface last read (the fire is on the floor).
    const physics::SmokeProduction p =
        physics::PlumeSmokeProduction(30.0, physics::Fuel{}, sim->interface_height_m());
    EXPECT_DOUBLE_EQ(f.production.volume_flow_m3_per_s, p.volume_flow_m3_per_s);
    EXPECT_DOUBLE_EQ(f.production.temperature_rise_k, p.temperature_rise_k);
    EXPECT_DOUBLE_EQ(f.production.soot_kg_per_s, p.soot_kg_per_s);
    planned += f.emission_particles_per_s * dt;
  }
  // Every particle the plume asked for was born (the fraction carries over), and the newest
  // ones carry the plume's temperature rise.
  EXPECT_NEAR(static_cast<double>(sim->counters().emitted), planned, 1.0);
  const int64_t next = sim->next_serial();
  EXPECT_EQ(sim->births().Lookup(static_cast<uint32_t>(next - 1), next),
            QuarterKelvin(OnlyFire(*sim).production.temperature_rise_k));
  EXPECT_GT(sim->births().Lookup(static_cast<uint32_t>(next - 1), next), 0.0f);
}

TEST(SimulationFirePhysicsTest, EachFiresBirthsCarryItsOwnPlumeTemperature) {
  // Two fires of different HRR deliver smoke at different temperatures; each burst of births
  // is recorded with its own fire's.
  smoke::v1::Scenario s = SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 10.0);
  AddFire(&s, "big", 0.4, 0.0, 0.4, 0.0625, 0.0, true)
      ->mutable_hrr()
      ->mutable_steady()
      ->set_hrr_kw(60.0);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  for (int step = 0; step < 12; ++step) {
    const int64_t before = sim->next_serial();
    ASSERT_THAT(sim->Step(), IsOk());
    const int64_t next = sim->next_serial();
    ASSERT_GT(next - before, 1) << "step " << step;
    const std::vector<FireReading> fires = sim->fires();
    ASSERT_EQ(fires.size(), 2u);
    ASSERT_NE(fires[0].production.temperature_rise_k, fires[1].production.temperature_rise_k);
    // The step's bursts are in fire order: the first birth is the small fire's, the last the
    // big one's.
    EXPECT_EQ(sim->births().Lookup(static_cast<uint32_t>(before), next),
              QuarterKelvin(fires[0].production.temperature_rise_k))
        << "step " << step;
    EXPECT_EQ(sim->births().Lookup(static_cast<uint32_t>(next - 1), next),
              QuarterKelvin(fires[1].production.temperature_rise_k))
        << "step " << step;
  }
}

TEST(SimulationFirePhysicsTest, InterfaceIsReReadEveryHalfSecondAndComesDown) {
  SMOKE_ASSERT_OK_AND_ASSIGN(
      std::unique_ptr<Simulation> sim,
      Simulation::Create(SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 30.0)));
  const uint64_t every =
      static_cast<uint64_t>(std::llround(kInterfaceEvery_s / sim->params().dt_s));
  double last_m = sim->interface_height_m();
  while (sim->time_s() < 4.0) {
    ASSERT_THAT(sim->Step(), IsOk());
    const double now_m = sim->interface_height_m();
    // The step that just ran was number step_index() - 1; only a multiple of `every` re-reads.
    if ((sim->step_index() - 1) % every != 0) {
      EXPECT_EQ(now_m, last_m) << "step " << sim->step_index() - 1;
    }
    EXPECT_GE(now_m, 0.0);
    EXPECT_LE(now_m, 1.5);
    last_m = now_m;
  }
  // By 4 s the room's smoke extent is below the ceiling, and the plume entrains up to it.
  EXPECT_LT(last_m, 1.5);
  const FireReading f = OnlyFire(*sim);
  EXPECT_NEAR(f.production.mass_flow_kg_per_s,
              physics::PlumeMassFlowKgPerS(physics::ConvectiveHrrKw(30.0), last_m), 1e-12);
}

// The plumes entrain up to the bottom of the layer that hangs from the ceiling. Smoke pooled
// round a burner before any layer has formed is no interface: were it taken for one (at the
// floor), the plume would stop entraining, the emission would drop to the expansion volume,
// the pool would clear, and the emission would swing by ~10x every re-read.
TEST(SimulationFirePhysicsTest, PlumeInterfaceIsTheBottomOfTheCeilingLayer) {
  smoke::v1::Scenario s = SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 60.0);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  const double h = sim->cells().cell_size_m();
  const double threshold = kLayerThresholdOfTarget * sim->params().target_particles_per_cell;
  const uint64_t every =
      static_cast<uint64_t>(std::llround(kInterfaceEvery_s / sim->params().dt_s));
  while (sim->time_s() < 3.0) {
    // Re-read at the start of the next step: check it against the profile it is read from.
    const bool rereads = sim->step_index() % every == 0;
    const std::vector<double> profile = Profile(*sim);
    ASSERT_THAT(sim->Step(), IsOk());
    if (!rereads || sim->counters().alive == 0) continue;
    SCOPED_TRACE(sim->time_s());
    const double interface_m = sim->interface_height_m();
    const size_t n = profile.size();
    if (profile[n - 1] < threshold && profile[n - 2] < threshold) {
      EXPECT_EQ(interface_m, h * static_cast<double>(n)) << "no layer under the ceiling yet";
    } else {
      EXPECT_EQ(interface_m, LayerHeight(profile, h, threshold));
    }
  }
}

TEST(SimulationFirePhysicsTest, ExtinguishDecaysLinearlyThenStopsBirthsAndReigniteRestarts) {
  // 40 kW reached over 2 s; out at t = 3 over 2 s; relit at t = 6.
  SMOKE_ASSERT_OK_AND_ASSIGN(
      std::unique_ptr<Simulation> sim,
      Simulation::Create(SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 40.0, 2.0)));
  const double dt = sim->params().dt_s;
  ASSERT_THAT(sim->RunUntil(1.0), IsOk());
  // The last step's HRR is the curve at its middle, 1 - dt / 2 s into the ramp.
  EXPECT_NEAR(OnlyFire(*sim).hrr_kw, 40.0 * (1.0 - dt / 2.0) / 2.0, 1e-9);
  ASSERT_THAT(sim->RunUntil(3.0), IsOk());
  EXPECT_NEAR(OnlyFire(*sim).hrr_kw, 40.0, 1e-9);

  ASSERT_THAT(sim->ExtinguishFire("burner", 2.0), IsOk());
  for (const double t : {3.5, 4.0, 4.5, 5.0}) {
    ASSERT_THAT(sim->RunUntil(t), IsOk());
    const FireReading f = OnlyFire(*sim);
    const double mid = t - dt / 2.0;
    EXPECT_NEAR(f.hrr_kw, 40.0 * (1.0 - (mid - 3.0) / 2.0), 1e-9) << "t = " << t;
    EXPECT_TRUE(f.burning) << "t = " << t;
    EXPECT_GT(f.emission_particles_per_s, 0.0);
  }
  ASSERT_THAT(sim->RunUntil(5.1), IsOk());
  FireReading out = OnlyFire(*sim);
  EXPECT_EQ(out.hrr_kw, 0.0);
  EXPECT_FALSE(out.burning);
  EXPECT_EQ(out.emission_particles_per_s, 0.0);
  EXPECT_EQ(out.production.soot_kg_per_s, 0.0);
  const int64_t emitted = sim->counters().emitted;
  const double produced_kg = sim->soot().produced_kg;
  ASSERT_THAT(sim->RunUntil(6.0), IsOk());
  EXPECT_EQ(sim->counters().emitted, emitted);  // no more births
  EXPECT_EQ(sim->soot().produced_kg, produced_kg);
  // Extinguishing an extinguished fire changes nothing.
  EXPECT_THAT(sim->ExtinguishFire("burner", 10.0), IsOk());

  // Re-ignited at t = 6, the curve restarts: its 2 s ramp again.
  ASSERT_THAT(sim->IgniteFire("burner"), IsOk());
  ASSERT_THAT(sim->RunUntil(7.0), IsOk());
  EXPECT_NEAR(OnlyFire(*sim).hrr_kw, 40.0 * (1.0 - dt / 2.0) / 2.0, 1e-9);
  EXPECT_GT(sim->counters().emitted, emitted);
  // Igniting a burning fire changes nothing either: the ramp goes on.
  ASSERT_THAT(sim->IgniteFire("burner"), IsOk());
  ASSERT_THAT(sim->RunUntil(8.0), IsOk());
  EXPECT_NEAR(OnlyFire(*sim).hrr_kw, 40.0 * (2.0 - dt / 2.0) / 2.0, 1e-9);
}

TEST(SimulationFirePhysicsTest, ExtinguishWithoutADecayUsesTheFiresOwn) {
  smoke::v1::Scenario s = SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 20.0);
  s.mutable_fires(0)->set_extinguish_decay_s(1.0);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  const double dt = sim->params().dt_s;
  ASSERT_THAT(sim->RunUntil(1.0), IsOk());
  ASSERT_THAT(sim->ExtinguishFire("burner"), IsOk());
  ASSERT_THAT(sim->RunUntil(1.5), IsOk());
  EXPECT_NEAR(OnlyFire(*sim).hrr_kw, 20.0 * (1.0 - (0.5 - dt / 2.0)), 1e-9);
  ASSERT_THAT(sim->RunUntil(2.1), IsOk());
  EXPECT_FALSE(OnlyFire(*sim).burning);
  // An explicit 0 puts it out at once.
  ASSERT_THAT(sim->IgniteFire("burner"), IsOk());
  ASSERT_THAT(sim->RunUntil(2.5), IsOk());
  EXPECT_NEAR(OnlyFire(*sim).hrr_kw, 20.0, 1e-9);
  ASSERT_THAT(sim->ExtinguishFire("burner", 0.0), IsOk());
  ASSERT_THAT(sim->Step(), IsOk());
  EXPECT_EQ(OnlyFire(*sim).hrr_kw, 0.0);
}

TEST(SimulationFirePhysicsTest, ExtinguishAndReigniteAtTheSameInstant) {
  smoke::v1::Scenario s = SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 20.0);
  s.mutable_fires(0)->set_ignited(false);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  ASSERT_THAT(sim->RunUntil(0.5), IsOk());
  EXPECT_EQ(OnlyFire(*sim).hrr_kw, 0.0);
  EXPECT_EQ(sim->counters().emitted, 0);
  // Ignite, extinguish and ignite again between two steps: each takes effect right after the
  // one before (HrrCurve accepts an event at the time of the previous one).
  ASSERT_THAT(sim->IgniteFire("burner"), IsOk());
  ASSERT_THAT(sim->ExtinguishFire("burner", 0.0), IsOk());
  ASSERT_THAT(sim->IgniteFire("burner"), IsOk());
  ASSERT_THAT(sim->Step(), IsOk());
  EXPECT_NEAR(OnlyFire(*sim).hrr_kw, 20.0, 1e-9);
  ASSERT_THAT(sim->ExtinguishFire("burner", 0.0), IsOk());
  ASSERT_THAT(sim->IgniteFire("burner"), IsOk());
  ASSERT_THAT(sim->ExtinguishFire("burner", 0.0), IsOk());
  ASSERT_THAT(sim->Step(), IsOk());
  EXPECT_EQ(OnlyFire(*sim).hrr_kw, 0.0);
}

TEST(SimulationFirePhysicsTest, UnignitedFireStartsItsCurveWhenIgnited) {
  smoke::v1::Scenario s = SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 20.0, 2.0);
  s.mutable_fires(0)->set_ignited(false);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  const double dt = sim->params().dt_s;
  ASSERT_THAT(sim->RunUntil(1.0), IsOk());
  EXPECT_FALSE(OnlyFire(*sim).burning);
  EXPECT_EQ(sim->counters().emitted, 0);
  EXPECT_EQ(sim->soot().produced_kg, 0.0);
  ASSERT_THAT(sim->IgniteFire("burner"), IsOk());
  ASSERT_THAT(sim->RunUntil(2.0), IsOk());
  EXPECT_NEAR(OnlyFire(*sim).hrr_kw, 20.0 * (1.0 - dt / 2.0) / 2.0, 1e-9);
  EXPECT_GT(sim->counters().emitted, 0);
}

TEST(SimulationFirePhysicsTest, SetFireHrrChangesTheHrrAtOnceOrFromTheNextIgnition) {
  SMOKE_ASSERT_OK_AND_ASSIGN(
      std::unique_ptr<Simulation> sim,
      Simulation::Create(SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 20.0, 2.0)));
  ASSERT_THAT(sim->RunUntil(0.5), IsOk());
  ASSERT_THAT(sim->SetFireHrr("burner", 50.0), IsOk());
  ASSERT_THAT(sim->Step(), IsOk());
  EXPECT_DOUBLE_EQ(OnlyFire(*sim).hrr_kw, 50.0);  // reached at once, not ramped
  ASSERT_THAT(sim->RunUntil(1.0), IsOk());
  EXPECT_DOUBLE_EQ(OnlyFire(*sim).hrr_kw, 50.0);
  const double produced_kg = sim->soot().produced_kg;
  ASSERT_THAT(sim->Step(), IsOk());
  EXPECT_NEAR(sim->soot().produced_kg - produced_kg,
              50.0 * sim->params().dt_s * DefaultSootKgPerKj(), 1e-15);

  // While out, the new HRR waits for the next ignition.
  ASSERT_THAT(sim->ExtinguishFire("burner", 0.0), IsOk());
  ASSERT_THAT(sim->SetFireHrr("burner", 10.0), IsOk());
  ASSERT_THAT(sim->RunUntil(1.5), IsOk());
  EXPECT_EQ(OnlyFire(*sim).hrr_kw, 0.0);
  ASSERT_THAT(sim->IgniteFire("burner"), IsOk());
  ASSERT_THAT(sim->Step(), IsOk());
  EXPECT_DOUBLE_EQ(OnlyFire(*sim).hrr_kw, 10.0);
  // SetFireHrr(0) leaves a fire with nothing to burn.
  ASSERT_THAT(sim->SetFireHrr("burner", 0.0), IsOk());
  ASSERT_THAT(sim->Step(), IsOk());
  EXPECT_FALSE(OnlyFire(*sim).burning);
}

TEST(SimulationFirePhysicsTest, ControlsThatDoNotFitTheFireAreRefused) {
  smoke::v1::Scenario s = SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 20.0);
  AddFire(&s, "bare", 0.4, 0.0, 0.4, 0.0625, 500.0, true);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  constexpr absl::StatusCode kState = absl::StatusCode::kFailedPrecondition;
  constexpr absl::StatusCode kBad = absl::StatusCode::kInvalidArgument;
  constexpr absl::StatusCode kMissing = absl::StatusCode::kNotFound;

  // An HRR for a bare source, a particle rate for a physical fire.
  EXPECT_THAT(sim->SetFireHrr("bare", 10.0), StatusIs(kState, "hrr_kw: fire \"bare\" is a bare"));
  EXPECT_THAT(sim->SetFireRate("burner", 10.0),
              StatusIs(kState, "emission_particles_per_s: fire \"burner\" has an hrr curve"));
  // Unknown fires.
  EXPECT_THAT(sim->SetFireHrr("nope", 10.0), StatusIs(kMissing, "nope"));
  EXPECT_THAT(sim->SetFireRate("nope", 10.0), StatusIs(kMissing, "nope"));
  EXPECT_THAT(sim->IgniteFire("nope"), StatusIs(kMissing, "nope"));
  EXPECT_THAT(sim->ExtinguishFire("nope"), StatusIs(kMissing, "nope"));
  // Bad values.
  EXPECT_THAT(sim->SetFireHrr("burner", -5.0), StatusIs(kBad, "hrr_kw"));
  EXPECT_THAT(sim->SetFireHrr("burner", std::nan("")), StatusIs(kBad, "hrr_kw"));
  EXPECT_THAT(sim->ExtinguishFire("burner", -1.0), StatusIs(kBad, "decay_s"));
  EXPECT_THAT(sim->ExtinguishFire("burner", std::nan("")), StatusIs(kBad, "decay_s"));
  EXPECT_THAT(sim->SetFireRate("bare", -1.0), StatusIs(kBad, ""));

  // What fits works on both kinds.
  EXPECT_THAT(sim->SetFireRate("bare", 400.0), IsOk());
  ASSERT_THAT(sim->Step(), IsOk());
  std::vector<FireReading> fires = sim->fires();
  ASSERT_EQ(fires.size(), 2u);
  EXPECT_TRUE(fires[0].physical);
  EXPECT_FALSE(fires[1].physical);
  EXPECT_EQ(fires[1].name, "bare");
  EXPECT_TRUE(fires[1].burning);
  EXPECT_EQ(fires[1].hrr_kw, 0.0);
  EXPECT_EQ(fires[1].emission_particles_per_s, 400.0);
  EXPECT_EQ(fires[1].production.volume_flow_m3_per_s, 0.0);
  EXPECT_THAT(sim->ExtinguishFire("bare"), IsOk());
  EXPECT_THAT(sim->ExtinguishFire("burner"), IsOk());
  ASSERT_THAT(sim->Step(), IsOk());
  fires = sim->fires();
  EXPECT_FALSE(fires[0].burning);
  EXPECT_FALSE(fires[1].burning);
  EXPECT_EQ(fires[1].emission_particles_per_s, 0.0);
  EXPECT_THAT(sim->IgniteFire("bare"), IsOk());
  EXPECT_THAT(sim->IgniteFire("burner"), IsOk());
  ASSERT_THAT(sim->Step(), IsOk());
  fires = sim->fires();
  EXPECT_TRUE(fires[0].burning);
  EXPECT_TRUE(fires[1].burning);
}

TEST(SimulationFirePhysicsTest, BareSourceMakesNoSoot) {
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim,
                             Simulation::Create(SmallFireScenario(smoke::v1::BACKEND_CPU, 500.0)));
  ASSERT_THAT(sim->RunUntil(1.0), IsOk());
  EXPECT_GT(sim->counters().emitted, 0);
  EXPECT_EQ(sim->soot().produced_kg, 0.0);
  EXPECT_EQ(sim->soot_per_particle_kg(), 0.0);
  const int64_t next = sim->next_serial();
  EXPECT_EQ(sim->births().Lookup(static_cast<uint32_t>(next - 1), next), 0.0f);
}

TEST(SimulationFirePhysicsTest, EventsChangeAndExtinguishAPhysicalFire) {
  smoke::v1::Scenario s = SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 20.0);
  smoke::v1::Event* change = s.add_events();
  change->set_time_s(1.0);
  change->mutable_change_fire()->set_fire("burner");
  change->mutable_change_fire()->set_hrr_kw(50.0);
  smoke::v1::Event* out = s.add_events();
  out->set_time_s(2.0);
  out->mutable_extinguish_fire()->set_fire("burner");
  out->mutable_extinguish_fire()->set_decay_s(1.0);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  const double dt = sim->params().dt_s;
  ASSERT_THAT(sim->RunUntil(1.0), IsOk());
  EXPECT_DOUBLE_EQ(OnlyFire(*sim).hrr_kw, 20.0);
  ASSERT_THAT(sim->RunUntil(1.5), IsOk());
  EXPECT_DOUBLE_EQ(OnlyFire(*sim).hrr_kw, 50.0);
  ASSERT_THAT(sim->RunUntil(2.5), IsOk());
  EXPECT_NEAR(OnlyFire(*sim).hrr_kw, 50.0 * (1.0 - (0.5 - dt / 2.0)), 1e-9);
  ASSERT_THAT(sim->RunUntil(3.1), IsOk());
  EXPECT_FALSE(OnlyFire(*sim).burning);
}

TEST(SimulationCreateTest, BadFirePhysicsNamesTheField) {
  smoke::v1::Scenario s = SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 20.0);
  s.mutable_fires(0)->mutable_hrr()->mutable_steady()->set_hrr_kw(-1.0);
  EXPECT_THAT(Simulation::Create(s), StatusIs(absl::StatusCode::kInvalidArgument,
                                              "fires[0].hrr.steady.hrr_kw"));
  s = SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 20.0);
  s.mutable_fires(0)->set_emission_particles_per_s(10.0);
  EXPECT_THAT(Simulation::Create(s), StatusIs(absl::StatusCode::kInvalidArgument,
                                              "fires[0].emission_particles_per_s"));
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

namespace smoke::sim {
namespace {

TEST(SimulationBirthLedgerTest, EntriesOfParticlesThatLeftArePrunedAndTheLivingKeepTheirs) {
  // A slow ramp changes the birth temperature at every interface re-read, so the ledger gains
  // about two entries a second; the open wall lets the old particles leave.
  smoke::v1::Scenario s = smoke::testing::SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, 20.0);
  smoke::v1::HrrTable* table = s.mutable_fires(0)->mutable_hrr()->mutable_table();
  smoke::v1::HrrPoint* from = table->add_points();
  from->set_t_s(0.0);
  from->set_hrr_kw(5.0);  // never 0, so every birth temperature is > 0
  smoke::v1::HrrPoint* to = table->add_points();
  to->set_t_s(1000.0);
  to->set_hrr_kw(20.0);
  s.mutable_settings()->set_dt_s(0.1);
  smoke::testing::AddOpening(s.mutable_room(), "wall", smoke::v1::WALL_X_MAX, 0.0, 1.5, 0.0, 1.5,
                             true);
  absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(s);
  ASSERT_TRUE(sim.ok()) << sim.status();
  size_t most = 0;
  for (double t = 10.0; t <= 240.0; t += 10.0) {
    ASSERT_TRUE((*sim)->RunUntil(t).ok());
    most = std::max(most, (*sim)->births().entries());
  }
  ASSERT_GT((*sim)->counters().exited, 0);
  // One entry per quarter kelvin of birth temperature at most (the ramp's plume cools from the
  // 500 K cap as it grows), and pruning drops those of particles that are gone.
  EXPECT_LT(most, 2 * kLedgerPruneEntries);
  ParticleSet alive;
  ASSERT_TRUE((*sim)->solver().ReadParticles(&alive).ok());
  ASSERT_FALSE(alive.empty());
  for (const uint32_t id : alive.id) {
    EXPECT_GT((*sim)->births().Lookup(id, (*sim)->next_serial()), 0.0f) << "particle " << id;
  }
}

}  // namespace
}  // namespace smoke::sim
