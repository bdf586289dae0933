// Stability of the simulation at the edges of what a scenario may ask for: extreme fires in
// small rooms, an hour of simulated time, rooms one or two cells across, openings and fires
// switched over and over, and a seeded sweep of accepted settings. After every step (every few
// on the long run) the invariants of tests/support/simulation_invariants.h hold (shared with
// the stress suite and the scenario fuzzer):
//   * every particle is finite, inside the room, in a free cell, with heat in [0, 1];
//   * emitted == alive + exited exactly, alive <= the particle budget;
//   * the density grid counts exactly the particles alive, none in a solid cell;
//   * soot produced == in room + exited (relative 1e-9);
//   * RoomObserver's layer heights lie in [0, H], its temperatures are finite and not below
//     ambient, every probe's visibility lies in (0, 30] m.
// Settings that cannot be stable (a step longer than the sub-step cap) are refused by the
// validator with a message that names the field and the cure.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "server/scenario/scenario_validator.h"
#include "server/sim/cell_map.h"
#include "server/sim/model_params.h"
#include "server/sim/particle_set.h"
#include "server/sim/simulation.h"
#include "tests/sim/sim_test_util.h"
#include "tests/support/simulation_invariants.h"
#include "tests/support/status_matchers.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::AddFire;
using ::smoke::testing::AddOpening;
using ::smoke::testing::IsOk;
using ::smoke::testing::MakeRoom;
using ::smoke::testing::StatusIs;
// Small rooms run on one worker: on a shared 2-core machine a pool costs more than it saves.
const SolverOptions kOneThread(1);

smoke::v1::Scenario EmptyScenario(double x_m, double y_m, double z_m, double cell_m,
                                  smoke::v1::Backend backend) {
  smoke::v1::Scenario s;
  s.set_name("stability");
  *s.mutable_room() = MakeRoom(x_m, y_m, z_m, cell_m);
  s.mutable_settings()->set_backend(backend);
  s.mutable_settings()->set_seed(11);
  return s;
}

// A physical fire burning `hrr_kw` steadily from t = 0 (when `ignited`).
smoke::v1::Fire* AddSteadyFire(smoke::v1::Scenario* s, const std::string& name, double x_m,
                               double y_m, double z_m, double area_m2, double hrr_kw,
                               bool ignited = true) {
  smoke::v1::Fire* fire = AddFire(s, name, x_m, y_m, z_m, area_m2, 0.0, ignited);
  fire->mutable_hrr()->mutable_steady()->set_hrr_kw(hrr_kw);
  return fire;
}

smoke::v1::Fire* AddTSquaredFire(smoke::v1::Scenario* s, const std::string& name, double x_m,
                                 double y_m, double z_m, double area_m2,
                                 smoke::v1::FireGrowth growth, double peak_kw) {
  smoke::v1::Fire* fire = AddFire(s, name, x_m, y_m, z_m, area_m2, 0.0, true);
  fire->mutable_hrr()->mutable_t_squared()->set_growth(growth);
  fire->mutable_hrr()->mutable_t_squared()->set_peak_kw(peak_kw);
  return fire;
}

void AddProbe(smoke::v1::Scenario* s, const std::string& name, double x_m, double y_m,
              double z_m) {
  smoke::v1::Probe* probe = s->add_probes();
  probe->set_name(name);
  probe->mutable_position_m()->set_x(x_m);
  probe->mutable_position_m()->set_y(y_m);
  probe->mutable_position_m()->set_z(z_m);
}

// The invariants of the file comment, shared with the stress suite and the scenario fuzzer.
using InvariantChecker = ::smoke::testing::SimulationInvariants;

std::string BackendName(smoke::v1::Backend backend) {
  return backend == smoke::v1::BACKEND_REFERENCE ? "Reference" : "Cpu";
}

// --- (1) Extreme fire: 5 MW in a 3 m cube -----------------------------------------------------

struct ExtremeCase {
  smoke::v1::Backend backend;
  double cell_m;
  int64_t budget;
};

class StabilityExtremeFireTest : public ::testing::TestWithParam<ExtremeCase> {};

// The plume delivers tens of m^3/s: the room reaches its budget within seconds, and emission
// then pauses and counts what it refuses, with the door open and after it is shut.
TEST_P(StabilityExtremeFireTest, FiveMegawattsInAThreeMetreRoomHitsTheBudgetCleanly) {
  const ExtremeCase& c = GetParam();
  smoke::v1::Scenario s = EmptyScenario(3.0, 3.0, 3.0, c.cell_m, c.backend);
  s.mutable_settings()->set_particle_budget(c.budget);
  AddOpening(s.mutable_room(), "door", smoke::v1::WALL_X_MAX, 1.0, 2.0, 0.0, 2.0, true);
  AddSteadyFire(&s, "pool", 1.5, 0.0, 1.5, 1.0, 5000.0);
  AddProbe(&s, "head", 1.0, 1.8, 1.0);
  AddProbe(&s, "corner", 0.05, 2.95, 0.05);
  ASSERT_THAT(scenario::ValidateScenario(s), IsOk());
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  InvariantChecker check(s, *sim);
  const int steps_per_s = static_cast<int>(std::lround(1.0 / sim->params().dt_s));

  ASSERT_THAT(check.StepAndCheck(*sim, 5 * steps_per_s, 2), IsOk());
  EXPECT_GT(sim->fires()[0].production.volume_flow_m3_per_s, 5.0);
  // Births top the room up to its budget each step; the door's outflow takes a few out again
  // within the same step.
  EXPECT_LE(check.max_alive(), c.budget);
  EXPECT_GE(check.max_alive(), c.budget - c.budget / 100) << "5 MW fills the room to its budget";
  const int64_t refused_open = sim->counters().refused;
  EXPECT_GT(refused_open, 0);
  EXPECT_GT(sim->counters().exited, 0) << "the open door lets smoke out";

  ASSERT_THAT(sim->SetOpening("door", false), IsOk());
  ASSERT_THAT(check.StepAndCheck(*sim, 3 * steps_per_s, 2), IsOk());
  const SimCounters closed = sim->counters();
  EXPECT_EQ(closed.alive, c.budget);
  EXPECT_GT(closed.refused, refused_open) << "the closed room keeps refusing";
  // Closed and full: nothing leaves, nothing is born, so the soot stays in the room.
  const int64_t exited_closed = closed.exited;
  ASSERT_THAT(check.StepAndCheck(*sim, steps_per_s, 2), IsOk());
  EXPECT_EQ(sim->counters().exited, exited_closed);
  EXPECT_EQ(sim->counters().alive, c.budget);
}

INSTANTIATE_TEST_SUITE_P(Stability, StabilityExtremeFireTest,
    ::testing::Values(ExtremeCase{smoke::v1::BACKEND_CPU, 0.1, 200'000},
                      ExtremeCase{smoke::v1::BACKEND_REFERENCE, 0.25, 8'000}),
    [](const ::testing::TestParamInfo<ExtremeCase>& param_info) {
      return BackendName(param_info.param.backend);
    });

// --- (2) One hour of simulated time -----------------------------------------------------------

// A 2 m room on 0.25 m cells at dt 1 s (3,600 steps): a t-squared fire grows, a door opens and
// closes, the fire is put out and relit; an hour later every invariant still holds.
TEST(StabilityLongRunTest, OneSimulatedHourKeepsEveryInvariant) {
  smoke::v1::Scenario s = EmptyScenario(2.0, 2.0, 2.0, 0.25, smoke::v1::BACKEND_CPU);
  s.mutable_settings()->set_dt_s(1.0);
  s.mutable_settings()->set_particle_budget(10'000);
  AddOpening(s.mutable_room(), "door", smoke::v1::WALL_X_MIN, 0.5, 1.5, 0.0, 1.75, false);
  smoke::v1::Fire* fire = AddTSquaredFire(&s, "bin", 1.0, 0.0, 1.0, 0.25,
                                          smoke::v1::FIRE_GROWTH_FAST, 150.0);
  fire->set_extinguish_decay_s(120.0);
  AddProbe(&s, "head", 1.4, 1.6, 1.4);
  auto event = [&s](double t_s) {
    smoke::v1::Event* e = s.add_events();
    e->set_time_s(t_s);
    return e;
  };
  auto door = [&](double t_s, bool open) {
    smoke::v1::SetOpening* set = event(t_s)->mutable_set_opening();
    set->set_opening("door");
    set->set_open(open);
  };
  door(600.0, true);
  door(1200.0, false);
  event(1500.0)->mutable_extinguish_fire()->set_fire("bin");
  event(2100.0)->mutable_ignite_fire()->set_fire("bin");
  door(2400.0, true);
  event(3000.0)->mutable_extinguish_fire()->set_fire("bin");
  ASSERT_THAT(scenario::ValidateScenario(s), IsOk());
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s, kOneThread));
  InvariantChecker check(s, *sim);

  ASSERT_THAT(check.StepAndCheck(*sim, 3600, 20), IsOk());
  EXPECT_DOUBLE_EQ(sim->time_s(), 3600.0);
  EXPECT_GT(sim->counters().exited, 0);
  EXPECT_GT(sim->soot().exited_kg, 0.0);
  EXPECT_DOUBLE_EQ(sim->fires()[0].hrr_kw, 0.0) << "put out at 3000 s over 120 s";
}

// --- (3) Tiny rooms ---------------------------------------------------------------------------

struct TinyRoom {
  std::string name;
  double x_m, y_m, z_m, cell_m;
  bool door;  // a door over the whole x_max wall
  double hrr_kw;
};

class StabilityTinyRoomTest
    : public ::testing::TestWithParam<std::tuple<TinyRoom, smoke::v1::Backend>> {};

// Rooms one cell wide, one cell high, one cell in all, two cells on a side: the samples reach
// three cells into the halo on every side, the plume entrains up to a ceiling a cell above the
// burner, and a probe's 3x3x3 block is clipped to the room.
TEST_P(StabilityTinyRoomTest, KeepsEveryInvariant) {
  const auto& [room, backend] = GetParam();
  smoke::v1::Scenario s = EmptyScenario(room.x_m, room.y_m, room.z_m, room.cell_m, backend);
  s.mutable_settings()->set_particle_budget(4'000);
  if (room.door) {
    AddOpening(s.mutable_room(), "door", smoke::v1::WALL_X_MAX, 0.0, room.z_m, 0.0, room.y_m,
               true);
  }
  AddSteadyFire(&s, "fire", 0.5 * room.x_m, 0.0, 0.5 * room.z_m, 0.04, room.hrr_kw);
  AddProbe(&s, "probe", 0.5 * room.x_m, 0.75 * room.y_m, 0.5 * room.z_m);
  ASSERT_THAT(scenario::ValidateScenario(s), IsOk());
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s, kOneThread));
  InvariantChecker check(s, *sim);
  ASSERT_THAT(check.StepAndCheck(*sim, 100), IsOk());
  EXPECT_GT(sim->counters().emitted, 0);
  if (room.door) {
    ASSERT_THAT(sim->SetOpening("door", false), IsOk());
    ASSERT_THAT(check.StepAndCheck(*sim, 40), IsOk());
    ASSERT_THAT(sim->SetOpening("door", true), IsOk());
  }
  ASSERT_THAT(sim->ExtinguishFire("fire"), IsOk());
  ASSERT_THAT(check.StepAndCheck(*sim, 40), IsOk());
}

INSTANTIATE_TEST_SUITE_P(Stability, StabilityTinyRoomTest,
    ::testing::Combine(
        ::testing::Values(TinyRoom{"OneCellWide", 0.1, 2.0, 2.0, 0.1, false, 20.0},
                          TinyRoom{"OneCellWideWithDoor", 0.1, 2.0, 2.0, 0.1, true, 20.0},
                          TinyRoom{"OneCellHigh", 2.0, 0.1, 2.0, 0.1, false, 20.0},
                          TinyRoom{"OneCellHighWithDoor", 2.0, 0.1, 2.0, 0.1, true, 20.0},
                          TinyRoom{"OneCell", 0.1, 0.1, 0.1, 0.1, false, 5.0},
                          TinyRoom{"OneCellChimney", 0.1, 3.0, 0.1, 0.1, true, 5.0},
                          TinyRoom{"TwoCellsEachWay", 0.2, 0.2, 0.2, 0.1, false, 50.0},
                          TinyRoom{"TwoCellsWithDoor", 0.2, 0.2, 0.2, 0.1, true, 50.0},
                          TinyRoom{"TwoCellsAtFiveMegawatts", 0.5, 0.5, 0.5, 0.25, false,
                                   5000.0}),
        ::testing::Values(smoke::v1::BACKEND_CPU, smoke::v1::BACKEND_REFERENCE)),
    [](const ::testing::TestParamInfo<std::tuple<TinyRoom, smoke::v1::Backend>>& param_info) {
      return std::get<0>(param_info.param).name +
             BackendName(std::get<1>(param_info.param));
    });

// --- (4) Openings and fires switched over and over --------------------------------------------

class StabilityToggleTest : public ::testing::TestWithParam<smoke::v1::Backend> {};

smoke::v1::Scenario ToggledRoom(smoke::v1::Backend backend) {
  smoke::v1::Scenario s = EmptyScenario(2.0, 1.5, 2.0, 0.125, backend);
  s.mutable_settings()->set_particle_budget(8'000);
  smoke::v1::Room* room = s.mutable_room();
  AddOpening(room, "door", smoke::v1::WALL_X_MAX, 0.5, 1.25, 0.0, 1.25, true);
  AddOpening(room, "window", smoke::v1::WALL_Z_MIN, 0.5, 1.5, 0.75, 1.25, true);
  smoke::v1::Opening* vent =
      AddOpening(room, "vent", smoke::v1::WALL_CEILING, 1.5, 1.75, 1.5, 1.75, true);
  vent->set_kind(smoke::v1::OPENING_KIND_VENT);
  smoke::v1::Box* table = room->add_obstacles();
  table->mutable_min_m()->set_x(0.25);
  table->mutable_min_m()->set_y(0.5);
  table->mutable_min_m()->set_z(1.25);
  table->mutable_max_m()->set_x(1.0);
  table->mutable_max_m()->set_y(0.625);
  table->mutable_max_m()->set_z(1.75);
  AddTSquaredFire(&s, "sofa", 1.0, 0.0, 0.75, 0.25, smoke::v1::FIRE_GROWTH_ULTRA_FAST, 400.0)
      ->set_extinguish_decay_s(1.5);
  AddSteadyFire(&s, "bin", 1.6, 0.0, 1.2, 0.0625, 60.0);
  AddProbe(&s, "head", 0.6, 1.2, 0.6);
  AddProbe(&s, "under-table", 0.6, 0.2, 1.5);
  return s;
}

// Every 2 s the openings flip, all shut then all open; every 3 s the fires are put out (with and
// without a decay) and relit, and their HRR is changed, to 0 among others.
TEST_P(StabilityToggleTest, OpeningsAndFiresSwitchedOverAndOver) {
  const smoke::v1::Scenario s = ToggledRoom(GetParam());
  ASSERT_THAT(scenario::ValidateScenario(s), IsOk());
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s, kOneThread));
  InvariantChecker check(s, *sim);
  const double hrr_kw[] = {0.0, 250.0, 0.0, 800.0, 30.0};
  const int rounds = GetParam() == smoke::v1::BACKEND_REFERENCE ? 4 : 8;
  for (int round = 0; round < rounds; ++round) {
    const bool open = round % 2 == 1;
    for (const char* name : {"door", "window", "vent"}) {
      ASSERT_THAT(sim->SetOpening(name, open), IsOk());
    }
    switch (round % 3) {
      case 0:
        ASSERT_THAT(sim->ExtinguishFire("sofa"), IsOk());
        ASSERT_THAT(sim->ExtinguishFire("bin", 0.0), IsOk());
        break;
      case 1:
        ASSERT_THAT(sim->IgniteFire("sofa"), IsOk());
        ASSERT_THAT(sim->IgniteFire("bin"), IsOk());
        break;
      case 2:
        ASSERT_THAT(sim->SetFireHrr("sofa", hrr_kw[(round / 3) % 5]), IsOk());
        ASSERT_THAT(sim->SetFireHrr("bin", hrr_kw[(round / 3 + 2) % 5]), IsOk());
        break;
    }
    ASSERT_THAT(check.StepAndCheck(*sim, 40), IsOk()) << "round " << round;
    // Both at once, mid-round: extinguish and relight on the same step.
    if (round % 4 == 3) {
      ASSERT_THAT(sim->ExtinguishFire("sofa", 5.0), IsOk());
      ASSERT_THAT(sim->IgniteFire("sofa"), IsOk());
    }
    ASSERT_THAT(check.StepAndCheck(*sim, 20), IsOk()) << "round " << round;
  }
  EXPECT_GT(sim->counters().exited, 0);
}

// The same through timed events, as a scenario file would play them.
TEST_P(StabilityToggleTest, TimedEventsSwitchOpeningsAndFires) {
  smoke::v1::Scenario s = ToggledRoom(GetParam());
  const double end_s = GetParam() == smoke::v1::BACKEND_REFERENCE ? 8.0 : 16.0;
  for (double t = 1.0; t < end_s; t += 1.0) {
    const int n = static_cast<int>(t);
    for (const char* name : {"door", "window", "vent"}) {
      smoke::v1::Event* e = s.add_events();
      e->set_time_s(t);
      e->mutable_set_opening()->set_opening(name);
      e->mutable_set_opening()->set_open(n % 2 == 0);
    }
    smoke::v1::Event* e = s.add_events();
    e->set_time_s(t);
    switch (n % 4) {
      case 0:
        e->mutable_extinguish_fire()->set_fire("sofa");
        break;
      case 1:
        e->mutable_ignite_fire()->set_fire("sofa");
        break;
      case 2:
        e->mutable_change_fire()->set_fire("bin");
        e->mutable_change_fire()->set_hrr_kw(n % 8 == 2 ? 0.0 : 120.0);
        break;
      case 3:
        e->mutable_extinguish_fire()->set_fire("bin");
        e->mutable_extinguish_fire()->set_decay_s(0.5);
        smoke::v1::Event* relight = s.add_events();
        relight->set_time_s(t + 0.5);
        relight->mutable_ignite_fire()->set_fire("bin");
        break;
    }
  }
  ASSERT_THAT(scenario::ValidateScenario(s), IsOk());
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s, kOneThread));
  InvariantChecker check(s, *sim);
  ASSERT_THAT(check.StepAndCheck(
      *sim, static_cast<int>(std::lround(end_s / sim->params().dt_s))), IsOk());
}

INSTANTIATE_TEST_SUITE_P(Stability, StabilityToggleTest,
                         ::testing::Values(smoke::v1::BACKEND_CPU, smoke::v1::BACKEND_REFERENCE),
                         [](const ::testing::TestParamInfo<smoke::v1::Backend>& param_info) {
                           return BackendName(param_info.param);
                         });

// --- (5) Validation ---------------------------------------------------------------------------

smoke::v1::Scenario StepLengthScenario(double cell_m, double dt_s, double speed_m_per_s,
                                       double diffusivity_m2_per_s = 0.0) {
  smoke::v1::Scenario s = EmptyScenario(2.0, 2.0, 2.0, cell_m, smoke::v1::BACKEND_CPU);
  s.mutable_settings()->set_dt_s(dt_s);
  s.mutable_settings()->set_speed_scale_m_per_s(speed_m_per_s);
  s.mutable_settings()->set_turbulent_diffusivity_m2_per_s(diffusivity_m2_per_s);
  AddSteadyFire(&s, "fire", 1.0, 0.0, 1.0, 0.25, 100.0);
  return s;
}

// 1 m/s for 0.5 s on 0.1 m cells: up to 1 * 0.5 * 3.4641 / 0.1 = 17.32 cells in a step, over the
// 16 sub-steps a step may take, so a sub-step could jump a one-cell wall.
TEST(StabilityValidationTest, StepBeyondTheSubStepCapIsRefusedWithTheCure) {
  const smoke::v1::Scenario s = StepLengthScenario(0.1, 0.5, 1.0);
  const absl::Status st = scenario::ValidateScenario(s);
  EXPECT_THAT(st, StatusIs(absl::StatusCode::kInvalidArgument,
                           "settings.speed_scale_m_per_s: with dt_s 0.5 and cell_size_m 0.1 a "
                           "step may move a particle 17.3205 cells"));
  EXPECT_EQ(st.message(),
            "settings.speed_scale_m_per_s: with dt_s 0.5 and cell_size_m 0.1 a step may move a "
            "particle 17.3205 cells ((speed_scale_m_per_s * dt_s * 3.4641 + turbulent kick 0 m) "
            "/ cell_size_m); at most 16 are stable: lower the speed scale, dt or "
            "turbulent_diffusivity_m2_per_s");
  // The simulation refuses it the same way, should a caller skip the validator.
  EXPECT_THAT(Simulation::Create(s),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "settings.speed_scale_m_per_s: with dt_s 0.5 and cell_size_m 0.1"));
}

// The turbulent kick adds to the step: sqrt(3) sqrt(2 D dt) = 1.73 m per axis at D = 1 m^2/s and
// dt = 0.5 s is 34.6 cells of 0.05 m on its own, however slow the sampled velocity.
TEST(StabilityValidationTest, TurbulentKickCountsTowardsTheStep) {
  EXPECT_THAT(scenario::ValidateScenario(StepLengthScenario(0.05, 0.5, 0.05, 1.0)),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "+ turbulent kick 1.73205 m) / cell_size_m); at most 16 are stable"));
  // The default diffusivity adds a fraction of a cell.
  EXPECT_THAT(scenario::ValidateScenario(StepLengthScenario(0.05, 0.5, 0.05, 0.005)), IsOk());
}

TEST(StabilityValidationTest, StepCapIsInclusiveAndScalesWithTheCell) {
  // u dt at exactly 16 cells of 0.1 m: accepted; a hair more: refused. Coarser cells allow more.
  const double at_cap_m = ModelParams::kMaxStepCells * 0.1 / ModelParams::kMaxSampleLengthCells;
  EXPECT_THAT(scenario::ValidateScenario(StepLengthScenario(0.1, 0.5, 0.999 * at_cap_m / 0.5)),
              IsOk());
  EXPECT_THAT(scenario::ValidateScenario(StepLengthScenario(0.1, 0.5, 1.001 * at_cap_m / 0.5)),
              StatusIs(absl::StatusCode::kInvalidArgument, "settings.speed_scale_m_per_s"));
  EXPECT_THAT(scenario::ValidateScenario(StepLengthScenario(0.2, 0.5, 1.001 * at_cap_m / 0.5)),
              IsOk());
  // The longest dt the settings allow still fails on fine cells at the default speed.
  EXPECT_THAT(scenario::ValidateScenario(StepLengthScenario(0.05, 10.0, 0.6)),
              StatusIs(absl::StatusCode::kInvalidArgument, "a step may move a particle"));
}

// Settings the validator accepts must keep every sub-step within one cell, whatever else adds
// to the step: the turbulent kick and the heat bias (whose weights reach 1 + rise_bias) as well
// as the sampled velocity. A one-cell partition splits the room; the fire burns on its left, so
// a particle right of it has jumped the wall.
struct TunnelCase {
  std::string name;
  double dt_s;
  double speed_m_per_s;
  double diffusivity_m2_per_s;
  double rise_bias;
  bool refused;  // the validator must refuse it
};

class StabilityTunnelTest : public ::testing::TestWithParam<TunnelCase> {};

TEST_P(StabilityTunnelTest, AcceptedSettingsNeverJumpAOneCellWall) {
  const TunnelCase& c = GetParam();
  const double h = 0.05;
  smoke::v1::Scenario s = EmptyScenario(1.0, 0.5, 0.5, h, smoke::v1::BACKEND_CPU);
  smoke::v1::Box* wall = s.mutable_room()->add_obstacles();
  wall->mutable_min_m()->set_x(0.5);
  wall->mutable_max_m()->set_x(0.5 + h);
  wall->mutable_max_m()->set_y(0.5);
  wall->mutable_max_m()->set_z(0.5);
  smoke::v1::SimSettings* set = s.mutable_settings();
  set->set_dt_s(c.dt_s);
  set->set_speed_scale_m_per_s(c.speed_m_per_s);
  set->set_turbulent_diffusivity_m2_per_s(c.diffusivity_m2_per_s);
  set->set_rise_bias(c.rise_bias);
  set->set_particle_budget(20'000);
  AddSteadyFire(&s, "fire", 0.25, 0.0, 0.25, 0.01, 20.0);
  const absl::Status valid = scenario::ValidateScenario(s);
  if (c.refused) {
    EXPECT_THAT(valid, StatusIs(absl::StatusCode::kInvalidArgument, "a step may move a particle"));
    return;
  }
  ASSERT_THAT(valid, IsOk());
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s, kOneThread));
  InvariantChecker check(s, *sim);
  ParticleSet particles;
  for (int step = 0; step < 30; ++step) {
    ASSERT_THAT(check.StepAndCheck(*sim, 1), IsOk());
    ASSERT_THAT(sim->solver().ReadParticles(&particles), IsOk());
    const auto beyond = std::count_if(particles.x.begin(), particles.x.end(),
                                      [&](float x) { return x >= 0.5f; });
    ASSERT_EQ(beyond, 0) << "of " << particles.size() << " particles, " << beyond
                         << " jumped the wall by t = " << sim->time_s()
                         << " s with settings the validator accepted: "
                         << s.settings().ShortDebugString();
  }
}

INSTANTIATE_TEST_SUITE_P(Stability, StabilityTunnelTest,
    ::testing::Values(
        // Sampled velocity alone at the cap: u dt 3.4641 / h = 15.9 cells.
        TunnelCase{"VelocityAtTheCap", 0.5, 0.459, 0.0, 0.0, false},
        // The kick alone: sqrt(3) sqrt(2 D dt) = 1.73 m = 35 cells per axis (before the kick
        // counted towards the step, 299 of 3,371 particles jumped the wall within 0.5 s).
        TunnelCase{"StrongMixing", 0.5, 0.05, 1.0, 0.0, true},
        // A hot particle's upward weight reaches 1 + rise_bias, beyond the velocity the cap
        // assumes; seen to hold in practice (the weighted mean rarely comes near the bound).
        TunnelCase{"StrongRiseBias", 0.5, 0.45, 0.0, 10.0, false}),
    [](const ::testing::TestParamInfo<TunnelCase>& param_info) { return param_info.param.name; });

// One random scenario inside the validated ranges (it may still be refused, as a whole).
smoke::v1::Scenario RandomScenario(uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  auto pick = [&rng](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  const double cells_m[] = {0.05, 0.1, 0.125, 0.2, 0.25, 0.3};
  const double h = cells_m[pick(6)];
  // At most ~12k cells, at least one cell per side.
  const double max_side_m = std::min(4.0, 22.0 * h);
  const double x = std::max(h, uniform(0.5 * h, max_side_m));
  const double y = std::max(h, uniform(0.5 * h, std::min(3.0, max_side_m)));
  const double z = std::max(h, uniform(0.5 * h, max_side_m));
  const auto backend = pick(4) == 0 ? smoke::v1::BACKEND_REFERENCE : smoke::v1::BACKEND_CPU;
  smoke::v1::Scenario s = EmptyScenario(x, y, z, h, backend);
  smoke::v1::SimSettings* set = s.mutable_settings();
  set->set_seed(seed);
  set->set_dt_s(std::exp(uniform(std::log(0.01), std::log(2.0))));
  set->set_speed_scale_m_per_s(std::exp(uniform(std::log(0.05), std::log(5.0))));
  set->set_particle_budget(backend == smoke::v1::BACKEND_REFERENCE ? 5'000 : 30'000);
  set->set_target_particles_per_cell(std::round(uniform(1.0, 20.0)));
  set->set_sample_levels(1 + pick(3));
  set->set_wall_mode(static_cast<smoke::v1::WallMode>(1 + pick(3)));
  set->set_bias_mode(static_cast<smoke::v1::BiasMode>(1 + pick(2)));
  set->set_turbulent_diffusivity_m2_per_s(pick(3) == 0 ? 0.0 : uniform(0.0, 0.05));
  if (pick(2) == 0) set->set_heat_decay_s(uniform(0.5, 60.0));
  if (pick(3) == 0) {
    AddOpening(s.mutable_room(), "door", smoke::v1::WALL_X_MAX, 0.0, z, 0.0,
               std::min(y, 2.0), pick(2) == 0);
  }
  if (pick(3) == 0 && x >= 3 * h && z >= 3 * h && y >= 3 * h) {
    smoke::v1::Box* box = s.mutable_room()->add_obstacles();
    box->mutable_min_m()->set_x(uniform(0.0, 0.4 * x));
    box->mutable_min_m()->set_y(uniform(0.3 * y, 0.6 * y));
    box->mutable_min_m()->set_z(0.0);
    box->mutable_max_m()->set_x(box->min_m().x() + uniform(h, 0.5 * x));
    box->mutable_max_m()->set_y(box->min_m().y() + uniform(h, 0.3 * y));
    box->mutable_max_m()->set_z(uniform(0.3 * z, z));
  }
  const int fires = 1 + pick(2);
  for (int f = 0; f < fires; ++f) {
    const double fx = uniform(0.0, x);
    const double fz = uniform(0.0, z);
    const double area = uniform(0.01, 1.0);
    const double hrr = std::exp(uniform(std::log(1.0), std::log(5000.0)));
    smoke::v1::Fire* fire = pick(2) == 0
                                ? AddSteadyFire(&s, absl::StrCat("fire", f), fx, 0.0, fz, area, hrr)
                                : AddTSquaredFire(&s, absl::StrCat("fire", f), fx, 0.0, fz, area,
                                                  static_cast<smoke::v1::FireGrowth>(1 + pick(4)),
                                                  hrr);
    fire->set_extinguish_decay_s(uniform(0.0, 2.0));
  }
  AddProbe(&s, "probe", 0.5 * x, 0.9 * y, 0.5 * z);
  return s;
}

// A seeded sweep: every accepted combination runs 50 steps keeping the invariants. A failure
// names its seed; RandomScenario(seed) rebuilds the case.
TEST(StabilityValidationTest, EveryAcceptedRandomScenarioRunsCleanly) {
  constexpr uint64_t kFirstSeed = 1000;
  constexpr int kCases = 40;
  int accepted = 0;
  for (uint64_t seed = kFirstSeed; seed < kFirstSeed + kCases; ++seed) {
    const smoke::v1::Scenario s = RandomScenario(seed);
    const absl::Status valid = scenario::ValidateScenario(s);
    if (!valid.ok()) {
      // Refusals must come with a field path, never an internal failure.
      EXPECT_EQ(valid.code(), absl::StatusCode::kInvalidArgument) << "seed " << seed << ": "
                                                                   << valid;
      continue;
    }
    ++accepted;
    absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(s, kOneThread);
    ASSERT_TRUE(sim.ok()) << "seed " << seed << ": " << sim.status();
    InvariantChecker check(s, **sim);
    ASSERT_THAT(check.StepAndCheck(**sim, 50), IsOk())
        << "seed " << seed << ": " << s.ShortDebugString();
  }
  // The sweep must exercise the simulation, not only the validator.
  EXPECT_GE(accepted, kCases / 2);
}

}  // namespace
}  // namespace smoke::sim
