#include "server/scenario/scenario_validator.h"

#include <functional>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/scenario/scenario_loader.h"
#include "server/sim/cell_map.h"
#include "smoke/v1/scenario.pb.h"
#include "tests/support/status_matchers.h"

namespace smoke::scenario {
namespace {

using smoke::testing::IsOk;
using smoke::testing::StatusIs;
using smoke::v1::Scenario;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// A small scenario that uses every feature once; each mutation below breaks exactly one rule.
// Cells are 0.25 m: the table covers cell centres 0.125..0.875 on x and z, 0.125..0.625 on y.
constexpr char kBaseScenario[] = R"pb(
  name: "base"
  room {
    size_m { x: 4 y: 3 z: 4 }
    cell_size_m: 0.25
    # A table in the corner, touching two walls and the floor.
    obstacles {
      min_m { x: 0 y: 0 z: 0 }
      max_m { x: 1 y: 0.75 z: 1 }
    }
    openings {
      name: "door"
      kind: OPENING_KIND_DOOR
      wall: WALL_X_MAX
      u_min_m: 1.5
      u_max_m: 2.5
      v_min_m: 0
      v_max_m: 2
    }
    openings {
      name: "vent"
      kind: OPENING_KIND_VENT
      wall: WALL_CEILING
      u_min_m: 3
      u_max_m: 3.5
      v_min_m: 3
      v_max_m: 3.5
      open: true
    }
  }
  settings { backend: BACKEND_REFERENCE dt_s: 0.05 }
  fires {
    name: "bin"
    position_m { x: 2 y: 0 z: 2 }
    area_m2: 0.25
    emission_particles_per_s: 100
    ignited: true
  }
  fires {
    name: "sofa"
    position_m { x: 3 y: 0 z: 1 }
    area_m2: 1
    emission_particles_per_s: 0
  }
  events {
    time_s: 0
    set_opening { opening: "door" open: true }
  }
  events {
    time_s: 5
    ignite_fire { fire: "sofa" }
  }
  events {
    time_s: 5
    change_fire { fire: "bin" emission_particles_per_s: 50 }
  }
  events {
    time_s: 10
    extinguish_fire { fire: "bin" }
  }
  probes {
    name: "head"
    position_m { x: 2 y: 1.8 z: 3 }
  }
  probes {
    name: "on_table"
    position_m { x: 0.5 y: 0.8 z: 0.5 }
  }
)pb";

Scenario Base() {
  absl::StatusOr<Scenario> scenario = ParseScenarioText(kBaseScenario, "base");
  EXPECT_THAT(scenario, IsOk());
  return scenario.ok() ? *scenario : Scenario();
}

TEST(ScenarioValidatorTest, BaseScenarioIsValid) { EXPECT_THAT(ValidateScenario(Base()), IsOk()); }

TEST(ScenarioValidatorTest, SettingsLeftUnsetAreValid) {
  Scenario scenario = Base();
  scenario.clear_settings();
  EXPECT_THAT(ValidateScenario(scenario), IsOk());
}

TEST(ScenarioValidatorTest, RoomAloneIsValid) {
  Scenario scenario;
  scenario.mutable_room()->mutable_size_m()->set_x(1);
  scenario.mutable_room()->mutable_size_m()->set_y(1);
  scenario.mutable_room()->mutable_size_m()->set_z(1);
  scenario.mutable_room()->set_cell_size_m(1);  // a single cell: as large as allowed
  EXPECT_THAT(ValidateScenario(scenario), IsOk());
}

TEST(ScenarioValidatorTest, EmptyScenarioFailsOnRoomSize) {
  EXPECT_THAT(ValidateScenario(Scenario()),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "room.size_m.x: must be finite and > 0, got 0"));
}

TEST(ScenarioValidatorTest, ReturnsTheFirstErrorInFieldOrder) {
  Scenario scenario = Base();
  scenario.mutable_probes(0)->set_name("");   // later
  scenario.mutable_fires(1)->set_area_m2(0);  // earlier: fires are checked before probes
  scenario.mutable_settings()->set_dt_s(-1);  // earliest: settings come before fires
  EXPECT_THAT(ValidateScenario(scenario),
              StatusIs(absl::StatusCode::kInvalidArgument, "settings.dt_s:"));
  scenario.clear_settings();
  EXPECT_THAT(ValidateScenario(scenario),
              StatusIs(absl::StatusCode::kInvalidArgument, "fires[1].area_m2:"));
}

TEST(ScenarioValidatorTest, GridAtTheLimitIsAcceptedAndOneLayerMoreIsNot) {
  Scenario scenario;
  smoke::v1::Room& room = *scenario.mutable_room();
  room.set_cell_size_m(1);
  room.mutable_size_m()->set_x(256);
  room.mutable_size_m()->set_y(128);
  room.mutable_size_m()->set_z(256);
  ASSERT_EQ(256 * 128 * 256, smoke::sim::CellMap::kMaxInteriorCells);
  EXPECT_THAT(ValidateScenario(scenario), IsOk());
  room.mutable_size_m()->set_y(129);
  EXPECT_THAT(ValidateScenario(scenario),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "room.cell_size_m: a grid of 256 x 129 x 256 = 8454144 cells exceeds the "
                       "limit of 8388608 cells"));
}

TEST(ScenarioValidatorTest, AbsurdGridIsRejectedWithoutOverflow) {
  Scenario scenario = Base();
  scenario.mutable_room()->set_cell_size_m(1e-200);
  EXPECT_THAT(ValidateScenario(scenario),
              StatusIs(absl::StatusCode::kInvalidArgument, "cells exceeds the limit of"));
}

TEST(ScenarioValidatorTest, ObstacleFillingAWholeSideIsAllowed) {
  Scenario scenario = Base();
  smoke::v1::Box& box = *scenario.mutable_room()->mutable_obstacles(0);
  box.mutable_max_m()->set_x(4);  // touches x = 0 and x = 4
  box.mutable_max_m()->set_z(0.5);
  EXPECT_THAT(ValidateScenario(scenario), IsOk());
}

TEST(ScenarioValidatorTest, OpeningEdgeOnACellCentreCoversIt) {
  Scenario scenario = Base();
  smoke::v1::Opening& door = *scenario.mutable_room()->mutable_openings(0);
  door.set_u_min_m(1.375);  // exactly the centre of cell 5
  door.set_u_max_m(1.4);
  EXPECT_THAT(ValidateScenario(scenario), IsOk());
}

TEST(ScenarioValidatorTest, PointsAreCheckedAgainstTheWholeCellsOfTheGrid) {
  Scenario scenario = Base();
  // 4.1 m holds 16 whole 0.25 m cells: the grid, and so the interior, ends at x = 4.
  scenario.mutable_room()->mutable_size_m()->set_x(4.1);
  EXPECT_THAT(ValidateScenario(scenario), IsOk());
  scenario.mutable_probes(0)->mutable_position_m()->set_x(4.05);
  EXPECT_THAT(ValidateScenario(scenario),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "probes[0].position_m.x: outside the room interior [0, 4) m, got 4.05"));
}

struct MutationCase {
  std::string name;
  std::function<void(Scenario&)> mutate;
  std::string message;  // a substring of the expected message; the code is InvalidArgument
};

class ScenarioValidatorMutationTest : public ::testing::TestWithParam<MutationCase> {};

TEST_P(ScenarioValidatorMutationTest, RejectsWithFieldPath) {
  Scenario scenario = Base();
  GetParam().mutate(scenario);
  EXPECT_THAT(ValidateScenario(scenario),
              StatusIs(absl::StatusCode::kInvalidArgument, GetParam().message));
}

smoke::v1::Room& RoomOf(Scenario& s) { return *s.mutable_room(); }
// Gives fire `i` a steady HRR curve (and no emission rate): a physical fire.
smoke::v1::Fire& MakePhysical(Scenario& s, int i, double hrr_kw = 50) {
  smoke::v1::Fire& fire = *s.mutable_fires(i);
  fire.clear_emission_particles_per_s();
  fire.mutable_hrr()->mutable_steady()->set_hrr_kw(hrr_kw);
  return fire;
}
// Points events[2] (a change_fire) at the sofa, made physical, with `hrr_kw`.
smoke::v1::ChangeFire& ChangePhysicalSofa(Scenario& s, double hrr_kw) {
  MakePhysical(s, 1);
  smoke::v1::ChangeFire& change = *s.mutable_events(2)->mutable_change_fire();
  change.set_fire("sofa");
  change.clear_emission_particles_per_s();
  change.set_hrr_kw(hrr_kw);
  return change;
}

TEST(ScenarioValidatorTest, NamesAndCountsAtTheirLimitsAreValid) {
  Scenario scenario = Base();
  scenario.set_name(std::string(kMaxNameBytes, 'n'));
  scenario.set_description(std::string(kMaxDescriptionBytes, 'd'));
  RoomOf(scenario).set_name(std::string(kMaxNameBytes, 'r'));
  scenario.mutable_fires(0)->set_name(std::string(kMaxNameBytes, 'f'));
  scenario.mutable_events(2)->mutable_change_fire()->set_fire(std::string(kMaxNameBytes, 'f'));
  scenario.mutable_events(3)->mutable_extinguish_fire()->set_fire(std::string(kMaxNameBytes, 'f'));
  while (scenario.probes_size() < ScenarioLimits::kDefaultMaxProbes) {
    *scenario.add_probes() = scenario.probes(0);
    scenario.mutable_probes(scenario.probes_size() - 1)
        ->set_name(absl::StrCat("p", scenario.probes_size()));
  }
  EXPECT_THAT(ValidateScenario(scenario), IsOk());
}

TEST(ScenarioValidatorTest, LimitsArePassedIn) {
  Scenario scenario = Base();
  ScenarioLimits limits;
  limits.max_fires = 1;
  EXPECT_THAT(ValidateScenario(scenario, limits),
              StatusIs(absl::StatusCode::kInvalidArgument, "fires: at most 1 fires, got 2"));
  limits = ScenarioLimits();
  limits.max_probes = 1;
  EXPECT_THAT(ValidateScenario(scenario, limits),
              StatusIs(absl::StatusCode::kInvalidArgument, "probes: at most 1 probes, got 2"));
  limits = ScenarioLimits();
  limits.max_obstacles = 0;
  EXPECT_THAT(ValidateScenario(scenario, limits),
              StatusIs(absl::StatusCode::kInvalidArgument, "room.obstacles: at most 0 obstacles"));
}

// 40,000 fires and 40,000 events cost 3.4 s of CPU per CreateRoom when every event searched the
// fires; with the names hashed the same scenario is checked in linear time. (No timing is
// asserted: the test shows that raised limits admit it and every event is still resolved.)
TEST(ScenarioValidatorTest, ManyFiresAndEventsAreResolvedByName) {
  Scenario scenario = Base();
  scenario.clear_events();
  ScenarioLimits limits;
  limits.max_fires = 40'000;
  limits.max_events = 40'000;
  while (scenario.fires_size() < limits.max_fires) {
    smoke::v1::Fire* fire = scenario.add_fires();
    *fire = scenario.fires(0);
    fire->set_name(absl::StrCat("fire", scenario.fires_size()));
  }
  for (int e = 0; e < limits.max_events; ++e) {
    smoke::v1::Event* event = scenario.add_events();
    event->set_time_s(1.0);
    event->mutable_ignite_fire()->set_fire(scenario.fires(limits.max_fires - 1 - e).name());
  }
  EXPECT_THAT(ValidateScenario(scenario, limits), IsOk());
  scenario.mutable_events(limits.max_events - 1)->mutable_ignite_fire()->set_fire("nope");
  EXPECT_THAT(ValidateScenario(scenario, limits),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "events[39999].ignite_fire.fire: unknown fire \"nope\""));
}

TEST(ScenarioValidatorTest, FirePhysicsFieldsAtTheirLimitsAreValid) {
  Scenario scenario = Base();
  smoke::v1::Fire& sofa = MakePhysical(scenario, 1);
  sofa.set_convective_fraction(1);
  sofa.set_soot_yield_kg_per_kg(0);
  sofa.set_heat_of_combustion_kj_per_kg(100000);
  sofa.set_extinguish_decay_s(0);
  ChangePhysicalSofa(scenario, 0);  // hrr_kw 0 is a valid change
  scenario.mutable_events(3)->mutable_extinguish_fire()->set_decay_s(0);
  scenario.mutable_probes(0)->set_visibility_factor(20);
  scenario.mutable_probes(1)->set_visibility_factor(8);
  scenario.mutable_probes(1)->set_detector_obscuration_percent_per_m(99.9);
  EXPECT_THAT(ValidateScenario(scenario), IsOk());
  // Every curve shape validates.
  for (const char* curve :
       {"steady { hrr_kw: 100 ramp_s: 2 }", "t_squared { growth: FIRE_GROWTH_SLOW peak_kw: 500 }",
        "t_squared { alpha_kw_per_s2: 0.01 peak_kw: 500 }",
        "linear_ramp { rate_kw_per_s: 5 peak_kw: 200 }",
        "table { points { t_s: 0 hrr_kw: 0 } points { t_s: 60 hrr_kw: 300 } }"}) {
    SCOPED_TRACE(curve);
    absl::StatusOr<Scenario> parsed = ParseScenarioText(
        absl::StrCat(kBaseScenario, "fires { name: \"pan\" position_m { x: 2 y: 0 z: 3 } ",
                     "area_m2: 0.25 hrr { ", curve, " } }"),
        "curve");
    ASSERT_THAT(parsed, IsOk());
    EXPECT_THAT(ValidateScenario(*parsed), IsOk());
  }
}
smoke::v1::Opening& OpeningOf(Scenario& s, int i) { return *s.mutable_room()->mutable_openings(i); }
smoke::v1::Box& ObstacleOf(Scenario& s, int i) { return *s.mutable_room()->mutable_obstacles(i); }

const MutationCase kMutations[] = {
    // Room size and grid.
    {"RoomSizeNegative", [](Scenario& s) { RoomOf(s).mutable_size_m()->set_x(-1); },
     "room.size_m.x: must be finite and > 0, got -1"},
    {"RoomSizeNaN", [](Scenario& s) { RoomOf(s).mutable_size_m()->set_y(kNaN); },
     "room.size_m.y: must be finite and > 0, got nan"},
    {"RoomSizeInfinite", [](Scenario& s) { RoomOf(s).mutable_size_m()->set_z(kInf); },
     "room.size_m.z: must be finite and > 0, got inf"},
    {"CellSizeZero", [](Scenario& s) { RoomOf(s).set_cell_size_m(0); },
     "room.cell_size_m: must be finite and > 0, got 0"},
    {"CellSizeNaN", [](Scenario& s) { RoomOf(s).set_cell_size_m(kNaN); },
     "room.cell_size_m: must be finite and > 0, got nan"},
    {"CellSizeLargerThanRoom", [](Scenario& s) { RoomOf(s).set_cell_size_m(3.5); },
     "room.cell_size_m: must not exceed the smallest room dimension (3 m), got 3.5"},
    {"GridTooLarge", [](Scenario& s) { RoomOf(s).set_cell_size_m(0.01); },
     "room.cell_size_m: a grid of 400 x 300 x 400 = 48000000 cells exceeds the limit of 8388608 "
     "cells"},
    // Obstacles.
    {"ObstacleNaN", [](Scenario& s) { ObstacleOf(s, 0).mutable_min_m()->set_z(kNaN); },
     "room.obstacles[0].min_m.z: must be finite, got nan"},
    {"ObstacleInfinite", [](Scenario& s) { ObstacleOf(s, 0).mutable_max_m()->set_x(kInf); },
     "room.obstacles[0].max_m.x: must be finite, got inf"},
    {"ObstacleEmpty", [](Scenario& s) { ObstacleOf(s, 0).mutable_min_m()->set_y(0.75); },
     "room.obstacles[0]: min_m.y must be < max_m.y, got 0.75 >= 0.75"},
    {"ObstacleBelowFloor", [](Scenario& s) { ObstacleOf(s, 0).mutable_min_m()->set_y(-0.5); },
     "room.obstacles[0].min_m.y: must be >= 0 (inside the room), got -0.5"},
    {"ObstacleThroughWall", [](Scenario& s) { ObstacleOf(s, 0).mutable_max_m()->set_x(5); },
     "room.obstacles[0].max_m.x: must be <= 4 (inside the room), got 5"},
    // Openings.
    {"OpeningNameEmpty", [](Scenario& s) { OpeningOf(s, 0).clear_name(); },
     "room.openings[0].name: must not be empty"},
    {"OpeningNameDuplicate", [](Scenario& s) { OpeningOf(s, 1).set_name("door"); },
     "room.openings[1].name: duplicate name \"door\" (also room.openings[0])"},
    {"OpeningKindUnset", [](Scenario& s) { OpeningOf(s, 0).clear_kind(); },
     "room.openings[0].kind: must be set"},
    {"OpeningKindUnknown",
     [](Scenario& s) { OpeningOf(s, 0).set_kind(static_cast<smoke::v1::OpeningKind>(9)); },
     "room.openings[0].kind: unknown OpeningKind 9"},
    {"OpeningWallUnset", [](Scenario& s) { OpeningOf(s, 1).clear_wall(); },
     "room.openings[1].wall: must be set"},
    {"OpeningWallUnknown",
     [](Scenario& s) { OpeningOf(s, 1).set_wall(static_cast<smoke::v1::Wall>(17)); },
     "room.openings[1].wall: unknown Wall 17"},
    {"OpeningUInverted",
     [](Scenario& s) {
       OpeningOf(s, 0).set_u_min_m(2.5);
       OpeningOf(s, 0).set_u_max_m(1.5);
     },
     "room.openings[0]: u_min_m must be < u_max_m, got 2.5 >= 1.5"},
    {"OpeningVEmpty", [](Scenario& s) { OpeningOf(s, 1).set_v_min_m(3.5); },
     "room.openings[1]: v_min_m must be < v_max_m, got 3.5 >= 3.5"},
    {"OpeningInfinite", [](Scenario& s) { OpeningOf(s, 0).set_u_max_m(kInf); },
     "room.openings[0].u_max_m: must be finite, got inf"},
    {"OpeningNaN", [](Scenario& s) { OpeningOf(s, 0).set_v_min_m(kNaN); },
     "room.openings[0].v_min_m: must be finite, got nan"},
    {"OpeningAboveCeiling", [](Scenario& s) { OpeningOf(s, 0).set_v_max_m(3.5); },
     "room.openings[0].v_max_m: must be <= 3 (v is the room's y on WALL_X_MAX, which spans "
     "[0, 3] m), got 3.5"},
    {"OpeningOffTheWall", [](Scenario& s) { OpeningOf(s, 1).set_u_min_m(-1); },
     "room.openings[1].u_min_m: must be >= 0"},
    {"OpeningCoversNoCellCentre", [](Scenario& s) { OpeningOf(s, 0).set_u_max_m(1.6); },
     "room.openings[0]: covers no cell centre of its wall (u range [1.5, 1.6] m"},
    // Settings: ModelParams' own message, with the field path completed.
    {"SettingsTimeStepZero", [](Scenario& s) { s.mutable_settings()->set_dt_s(0); },
     "settings.dt_s: must be in (0, 10], got 0"},
    {"SettingsSampleLevels", [](Scenario& s) { s.mutable_settings()->set_sample_levels(4); },
     "settings.sample_levels: must be 1, 2 or 3, got 4"},
    {"SettingsStepTooLong",
     [](Scenario& s) { s.mutable_settings()->set_speed_scale_m_per_s(30.0); },
     "settings.speed_scale_m_per_s: with dt_s 0.05 and cell_size_m"},
    {"SettingsBackendUnknown",
     [](Scenario& s) { s.mutable_settings()->set_backend(static_cast<smoke::v1::Backend>(42)); },
     "settings.backend:"},
    // Fires.
    {"FireNameEmpty", [](Scenario& s) { s.mutable_fires(1)->clear_name(); },
     "fires[1].name: must not be empty"},
    {"FireNameDuplicate", [](Scenario& s) { s.mutable_fires(1)->set_name("bin"); },
     "fires[1].name: duplicate name \"bin\" (also fires[0])"},
    {"FireAreaZero", [](Scenario& s) { s.mutable_fires(0)->set_area_m2(0); },
     "fires[0].area_m2: must be finite and > 0, got 0"},
    {"FireAreaNaN", [](Scenario& s) { s.mutable_fires(0)->set_area_m2(kNaN); },
     "fires[0].area_m2: must be finite and > 0, got nan"},
    {"FireEmissionNegative", [](Scenario& s) { s.mutable_fires(1)->set_emission_particles_per_s(-1); },
     "fires[1].emission_particles_per_s: must be in [0, 1e+09] particles/s, got -1"},
    {"FireEmissionInfinite",
     [](Scenario& s) { s.mutable_fires(0)->set_emission_particles_per_s(kInf); },
     "fires[0].emission_particles_per_s: must be in [0, 1e+09] particles/s, got inf"},
    {"FirePositionNaN", [](Scenario& s) { s.mutable_fires(0)->mutable_position_m()->set_x(kNaN); },
     "fires[0].position_m.x: must be finite, got nan"},
    {"FireBelowFloor", [](Scenario& s) { s.mutable_fires(0)->mutable_position_m()->set_y(-0.1); },
     "fires[0].position_m.y: outside the room interior [0, 3) m, got -0.1"},
    {"FireOnFarWall", [](Scenario& s) { s.mutable_fires(0)->mutable_position_m()->set_x(4); },
     "fires[0].position_m.x: outside the room interior [0, 4) m, got 4"},
    {"FireInObstacle",
     [](Scenario& s) {
       smoke::v1::Vec3& p = *s.mutable_fires(1)->mutable_position_m();
       p.set_x(0.5);
       p.set_y(0.25);
       p.set_z(0.5);
     },
     "fires[1].position_m: inside obstacle (solid cell)"},
    // Fire physics: FireSpecFromProto's message, with the fire's path in front.
    {"FireHrrNegative", [](Scenario& s) { MakePhysical(s, 0, -1); },
     "fires[0].hrr.steady.hrr_kw must be finite and >= 0, got -1"},
    {"FireHrrRampNaN",
     [](Scenario& s) { MakePhysical(s, 0).mutable_hrr()->mutable_steady()->set_ramp_s(kNaN); },
     "fires[0].hrr.steady.ramp_s must be finite and >= 0, got nan"},
    {"FireHrrWithoutShape", [](Scenario& s) { s.mutable_fires(1)->mutable_hrr(); },
     "fires[1].hrr.shape: no curve set"},
    {"FireHrrTableNotIncreasing",
     [](Scenario& s) {
       smoke::v1::HrrTable& table = *s.mutable_fires(1)->mutable_hrr()->mutable_table();
       table.add_points()->set_t_s(5);
       table.add_points()->set_t_s(5);
     },
     "fires[1].hrr.table.points[1].t_s must be > points[0].t_s (5), got 5"},
    {"FireHrrTSquaredGrowthAndAlpha",
     [](Scenario& s) {
       smoke::v1::TSquaredHrr& t2 = *s.mutable_fires(1)->mutable_hrr()->mutable_t_squared();
       t2.set_growth(smoke::v1::FIRE_GROWTH_FAST);
       t2.set_alpha_kw_per_s2(0.05);
       t2.set_peak_kw(100);
     },
     "fires[1].hrr.t_squared: give growth or alpha_kw_per_s2, not both"},
    {"FireHrrAndEmission",
     [](Scenario& s) { s.mutable_fires(0)->mutable_hrr()->mutable_steady()->set_hrr_kw(100); },
     "fires[0].emission_particles_per_s: must be 0 for a fire with an hrr"},
    {"FireFuelWithoutHrr", [](Scenario& s) { s.mutable_fires(1)->set_soot_yield_kg_per_kg(0.05); },
     "fires[1].hrr: required when convective_fraction, soot_yield_kg_per_kg, "
     "heat_of_combustion_kj_per_kg or extinguish_decay_s is set"},
    {"FireDecayWithoutHrr", [](Scenario& s) { s.mutable_fires(0)->set_extinguish_decay_s(5); },
     "fires[0].hrr: required when"},
    {"FireSootYieldAboveOne", [](Scenario& s) { MakePhysical(s, 1).set_soot_yield_kg_per_kg(2); },
     "fires[1].soot_yield_kg_per_kg: must be in [0, 1], got 2"},
    {"FireConvectiveFractionZero",
     [](Scenario& s) { MakePhysical(s, 1).set_convective_fraction(0); },
     "fires[1].convective_fraction: must be in (0, 1], got 0"},
    {"FireHeatOfCombustionTooLow",
     [](Scenario& s) { MakePhysical(s, 1).set_heat_of_combustion_kj_per_kg(10); },
     "fires[1].heat_of_combustion_kj_per_kg: must be in [1000, 100000], got 10"},
    {"FireExtinguishDecayNegative",
     [](Scenario& s) { MakePhysical(s, 1).set_extinguish_decay_s(-1); },
     "fires[1].extinguish_decay_s: must be in [0, 86400], got -1"},
    // Events.
    {"EventTimeNegative", [](Scenario& s) { s.mutable_events(0)->set_time_s(-1); },
     "events[0].time_s: must be finite and >= 0, got -1"},
    {"EventTimeNaN", [](Scenario& s) { s.mutable_events(2)->set_time_s(kNaN); },
     "events[2].time_s: must be finite and >= 0, got nan"},
    {"EventBackInTime", [](Scenario& s) { s.mutable_events(3)->set_time_s(3); },
     "events[3].time_s: events must not go back in time (3 after 5)"},
    {"EventWithoutAction", [](Scenario& s) { s.mutable_events(1)->clear_action(); },
     "events[1]: no action set"},
    {"IgniteUnknownFire",
     [](Scenario& s) { s.mutable_events(1)->mutable_ignite_fire()->set_fire("couch"); },
     "events[1].ignite_fire.fire: unknown fire \"couch\""},
    {"ChangeUnknownFire",
     [](Scenario& s) { s.mutable_events(2)->mutable_change_fire()->clear_fire(); },
     "events[2].change_fire.fire: unknown fire \"\""},
    {"ChangeFireEmissionNegative",
     [](Scenario& s) {
       s.mutable_events(2)->mutable_change_fire()->set_emission_particles_per_s(-3);
     },
     "events[2].change_fire.emission_particles_per_s: must be in [0, 1e+09] particles/s, got -3"},
    {"ChangeFireHrrOnBareSource",
     [](Scenario& s) { s.mutable_events(2)->mutable_change_fire()->set_hrr_kw(10); },
     "events[2].change_fire.hrr_kw: fire \"bin\" is a bare model source without an hrr curve"},
    {"ChangeFireWithoutHrrOnPhysicalFire",
     [](Scenario& s) { ChangePhysicalSofa(s, 10).clear_hrr_kw(); },
     "events[2].change_fire.hrr_kw: required for fire \"sofa\", which has an hrr curve"},
    {"ChangeFireEmissionOnPhysicalFire",
     [](Scenario& s) { ChangePhysicalSofa(s, 10).set_emission_particles_per_s(50); },
     "events[2].change_fire.emission_particles_per_s: must be 0 for fire \"sofa\", which has "
     "an hrr curve (use hrr_kw)"},
    {"ChangeFireHrrNegative", [](Scenario& s) { ChangePhysicalSofa(s, -5); },
     "events[2].change_fire.hrr_kw: must be in [0, 1e+06] kW, got -5"},
    {"ChangeFireHrrOverTheLimit", [](Scenario& s) { ChangePhysicalSofa(s, 2e6); },
     "events[2].change_fire.hrr_kw: must be in [0, 1e+06] kW, got 2e+06"},
    {"ChangeFireHrrInfinite", [](Scenario& s) { ChangePhysicalSofa(s, kInf); },
     "events[2].change_fire.hrr_kw: must be in [0, 1e+06] kW, got inf"},
    {"ExtinguishDecayNegative",
     [](Scenario& s) { s.mutable_events(3)->mutable_extinguish_fire()->set_decay_s(-1); },
     "events[3].extinguish_fire.decay_s: must be finite and >= 0, got -1"},
    {"ExtinguishDecayNaN",
     [](Scenario& s) { s.mutable_events(3)->mutable_extinguish_fire()->set_decay_s(kNaN); },
     "events[3].extinguish_fire.decay_s: must be finite and >= 0, got nan"},
    {"ExtinguishUnknownFire",
     [](Scenario& s) { s.mutable_events(3)->mutable_extinguish_fire()->set_fire("BIN"); },
     "events[3].extinguish_fire.fire: unknown fire \"BIN\""},
    {"SetUnknownOpening",
     [](Scenario& s) { s.mutable_events(0)->mutable_set_opening()->set_opening("door2"); },
     "events[0].set_opening.opening: unknown opening \"door2\""},
    {"SetOpeningNamedLikeAFire",
     [](Scenario& s) { s.mutable_events(0)->mutable_set_opening()->set_opening("bin"); },
     "events[0].set_opening.opening: unknown opening \"bin\""},
    // Probes.
    {"ProbeNameEmpty", [](Scenario& s) { s.mutable_probes(0)->clear_name(); },
     "probes[0].name: must not be empty"},
    {"ProbeNameDuplicate", [](Scenario& s) { s.mutable_probes(1)->set_name("head"); },
     "probes[1].name: duplicate name \"head\" (also probes[0])"},
    {"ProbePositionInfinite",
     [](Scenario& s) { s.mutable_probes(0)->mutable_position_m()->set_y(-kInf); },
     "probes[0].position_m.y: must be finite, got -inf"},
    {"ProbeOutsideRoom", [](Scenario& s) { s.mutable_probes(0)->mutable_position_m()->set_z(4.5); },
     "probes[0].position_m.z: outside the room interior [0, 4) m, got 4.5"},
    {"ProbeInObstacle", [](Scenario& s) { s.mutable_probes(1)->mutable_position_m()->set_y(0.5); },
     "probes[1].position_m: inside obstacle (solid cell)"},
    {"ProbeVisibilityFactorZero", [](Scenario& s) { s.mutable_probes(0)->set_visibility_factor(0); },
     "probes[0].visibility_factor: must be in (0, 20], got 0"},
    {"ProbeVisibilityFactorTooLarge",
     [](Scenario& s) { s.mutable_probes(1)->set_visibility_factor(25); },
     "probes[1].visibility_factor: must be in (0, 20], got 25"},
    {"ProbeVisibilityFactorNaN",
     [](Scenario& s) { s.mutable_probes(0)->set_visibility_factor(kNaN); },
     "probes[0].visibility_factor: must be in (0, 20], got nan"},
    {"ProbeDetectorThresholdZero",
     [](Scenario& s) { s.mutable_probes(0)->set_detector_obscuration_percent_per_m(0); },
     "probes[0].detector_obscuration_percent_per_m: must be in (0, 100), got 0"},
    {"ProbeDetectorThresholdHundred",
     [](Scenario& s) { s.mutable_probes(1)->set_detector_obscuration_percent_per_m(100); },
     "probes[1].detector_obscuration_percent_per_m: must be in (0, 100), got 100"},
    // Sizes (issue #22): every name, count and table is bounded.
    {"ScenarioNameTooLong", [](Scenario& s) { s.set_name(std::string(65, 'n')); },
     "name: must be at most 64 bytes, got 65"},
    {"DescriptionTooLong",
     [](Scenario& s) { s.set_description(std::string(kMaxDescriptionBytes + 1, 'd')); },
     "description: must be at most 16384 bytes, got 16385"},
    {"RoomNameMegabytes",  // a 3 MB room name rode in every frame
     [](Scenario& s) { RoomOf(s).set_name(std::string(3 << 20, 'r')); },
     "room.name: must be at most 64 bytes, got 3145728"},
    {"FireNameTooLong", [](Scenario& s) { s.mutable_fires(1)->set_name(std::string(2 << 20, 'f')); },
     "fires[1].name: must be at most 64 bytes, got 2097152"},
    {"OpeningNameTooLong",
     [](Scenario& s) { RoomOf(s).mutable_openings(0)->set_name(std::string(65, 'o')); },
     "room.openings[0].name: must be at most 64 bytes, got 65"},
    {"ProbeNameTooLong", [](Scenario& s) { s.mutable_probes(0)->set_name(std::string(65, 'p')); },
     "probes[0].name: must be at most 64 bytes, got 65"},
    {"SpaceNameTooLong",
     [](Scenario& s) {
       smoke::v1::Space* space = RoomOf(s).add_spaces();
       space->set_name(std::string(65, 's'));
       *space->mutable_box_m()->mutable_max_m() = RoomOf(s).size_m();
     },
     "room.spaces[0].name: must be 1-64 characters, got 65"},
    {"TooManyFires",
     [](Scenario& s) {
       for (int i = 0; i <= ScenarioLimits::kDefaultMaxFires; ++i) {
         *s.add_fires() = s.fires(0);
         s.mutable_fires(s.fires_size() - 1)->set_name(absl::StrCat("extra", i));
       }
     },
     "fires: at most 256 fires, got 259"},
    {"TooManyProbes",  // 40,000 probes made GetRoomStatus 6.6 MB
     [](Scenario& s) {
       for (int i = 0; i < 40'000; ++i) *s.add_probes() = s.probes(0);
     },
     "probes: at most 1024 probes, got 40002"},
    {"TooManyEvents",
     [](Scenario& s) {
       for (int i = 0; i < ScenarioLimits::kDefaultMaxEvents; ++i) *s.add_events() = s.events(3);
     },
     "events: at most 10000 events, got 10004"},
    {"TooManyOpenings",
     [](Scenario& s) {
       for (int i = 0; i < ScenarioLimits::kDefaultMaxOpenings; ++i) {
         *RoomOf(s).add_openings() = RoomOf(s).openings(0);
       }
     },
     "room.openings: at most 1024 openings, got 1026"},
    {"ObstaclesCoverTheGridManyTimes",  // their cells, not their count, are CellMap::Build's cost
     [](Scenario& s) {
       smoke::v1::Box whole;
       *whole.mutable_max_m() = RoomOf(s).size_m();
       RoomOf(s).clear_obstacles();
       for (int i = 0; i < 5; ++i) *RoomOf(s).add_obstacles() = whole;
     },
     "room.obstacles[4]: the obstacles up to here cover 15360 cells, over 4 times the room's "
     "3072 cells"},
    {"HrrTableTooLong",
     [](Scenario& s) {
       smoke::v1::HrrTable* table = MakePhysical(s, 1).mutable_hrr()->mutable_table();
       for (int i = 0; i <= kMaxHrrTablePoints; ++i) {
         smoke::v1::HrrPoint* point = table->add_points();
         point->set_t_s(i);
         point->set_hrr_kw(10);
       }
     },
     "fires[1].hrr.table.points: at most 10000 points, got 10001"},
};

INSTANTIATE_TEST_SUITE_P(EveryRule, ScenarioValidatorMutationTest, ::testing::ValuesIn(kMutations),
                         [](const ::testing::TestParamInfo<MutationCase>& param_info) {
                           return param_info.param.name;
                         });

}  // namespace
}  // namespace smoke::scenario
