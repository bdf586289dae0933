// Buildings: spaces on one grid, the walls between them, internal openings, and the outputs per
// space (CellMap, the scenario validator, RoomObserver, Simulation).
#include <memory>
#include <string>

#include "google/protobuf/text_format.h"
#include "gtest/gtest.h"
#include "server/scenario/scenario_loader.h"
#include "server/scenario/scenario_validator.h"
#include "server/sim/cell_map.h"
#include "server/sim/room_observer.h"
#include "server/sim/simulation.h"
#include "server/sim/simulation_state.h"
#include "smoke/v1/scenario.pb.h"
#include "tests/support/status_matchers.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;

// Two 1.5 m x 1.5 m x 1.5 m rooms on 0.25 m cells side by side along x, the cell column
// x 1.5-1.75 between them wall, a door 0.5 m wide and 1.25 m high through it; a 15 kW fire in
// room "a". Room "b" has a window to the outside in its far wall.
constexpr char kTwoRooms[] = R"pb(
  name: "two-rooms"
  room {
    name: "flat"
    size_m { x: 3.25 y: 1.5 z: 1.5 }
    cell_size_m: 0.25
    spaces {
      name: "a"
      box_m { min_m { x: 0 y: 0 z: 0 } max_m { x: 1.5 y: 1.5 z: 1.5 } }
    }
    spaces {
      name: "b"
      box_m { min_m { x: 1.75 y: 0 z: 0 } max_m { x: 3.25 y: 1.5 z: 1.5 } }
    }
    openings {
      name: "door"
      kind: OPENING_KIND_DOOR
      box_m { min_m { x: 1.5 y: 0 z: 0.5 } max_m { x: 1.75 y: 1.25 z: 1.0 } }
      open: true
    }
    openings {
      name: "window"
      kind: OPENING_KIND_WINDOW
      wall: WALL_X_MAX
      u_min_m: 0.5
      u_max_m: 1.0
      v_min_m: 0.5
      v_max_m: 1.25
      open: false
    }
  }
  settings { backend: BACKEND_CPU seed: 3 }
  fires {
    name: "burner"
    position_m { x: 0.75 y: 0 z: 0.75 }
    area_m2: 0.0625
    hrr { steady { hrr_kw: 15 ramp_s: 1 } }
    ignited: true
  }
  probes {
    name: "in_b"
    position_m { x: 2.5 y: 1.2 z: 0.75 }
  }
)pb";

smoke::v1::Scenario TwoRooms() {
  absl::StatusOr<smoke::v1::Scenario> s = scenario::ParseScenarioText(kTwoRooms, "two-rooms");
  EXPECT_THAT(s, IsOk());
  return s.ok() ? *s : smoke::v1::Scenario();
}

TEST(BuildingCellMapTest, SpacesAreFreeAndTheWallBetweenThemSolid) {
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(TwoRooms().room()));
  ASSERT_EQ(map.spaces().size(), 2u);
  EXPECT_EQ(map.spaces()[0].name, "a");
  EXPECT_EQ(map.spaces()[1].name, "b");
  EXPECT_EQ(map.spaces()[1].j_min, 0);
  EXPECT_EQ(map.spaces()[1].j_max, 6);
  // x cells 0-5 are "a", 6 is the wall, 7-12 are "b".
  EXPECT_EQ(map.SpaceOf(map.Index(5, 0, 0)), 0);
  EXPECT_EQ(map.SpaceOf(map.Index(7, 0, 0)), 1);
  EXPECT_EQ(map.SpaceOf(map.Index(6, 0, 0)), -1);
  EXPECT_EQ(map.Type(map.Index(6, 0, 0)), CellType::kSolid);   // wall beside the door
  EXPECT_EQ(map.Type(map.Index(6, 5, 2)), CellType::kSolid);   // over the door head
  EXPECT_EQ(map.Type(map.Index(6, 4, 2)), CellType::kFree);    // in the open door
  EXPECT_EQ(map.FreeCells(), 2 * 6 * 6 * 6 + 5 * 2);
  const CellMap::OpeningGeometry& door = map.openings()[0];
  EXPECT_TRUE(door.internal);
  EXPECT_EQ(door.space_a + door.space_b, 1);  // joins a and b
  EXPECT_DOUBLE_EQ(door.head_m, 1.25);
  EXPECT_DOUBLE_EQ(door.width_m, 0.5);
  EXPECT_EQ(map.openings()[1].space_a, 1);  // the window opens from "b"
}

TEST(BuildingCellMapTest, ClosingTheDoorMakesItWallAndParticlesThereMayStay) {
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(TwoRooms().room()));
  const uint64_t before = map.version();
  ASSERT_THAT(map.SetOpening("door", false), IsOk());
  EXPECT_GT(map.version(), before);
  const int64_t door_cell = map.Index(6, 2, 2);
  EXPECT_EQ(map.Type(door_cell), CellType::kSolid);
  EXPECT_TRUE(map.MayHoldParticle(door_cell));
  EXPECT_FALSE(map.MayHoldParticle(map.Index(6, 0, 0)));
  ASSERT_THAT(map.SetOpening("door", true), IsOk());
  EXPECT_EQ(map.Type(door_cell), CellType::kFree);
}

TEST(BuildingCellMapTest, WithoutSpacesTheRoomIsOneSpaceNamedAfterIt) {
  smoke::v1::Room room = TwoRooms().room();
  room.clear_spaces();
  room.mutable_openings()->DeleteSubrange(0, 1);
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(room));
  ASSERT_EQ(map.spaces().size(), 1u);
  EXPECT_EQ(map.spaces()[0].name, "flat");
  EXPECT_EQ(map.FreeCells(), map.interior_cells());
}

struct BadBuilding {
  std::string name;
  std::string mutation;  // appended to the room
  std::string field;     // the start of the message
};

class BuildingValidatorTest : public ::testing::TestWithParam<BadBuilding> {};

TEST_P(BuildingValidatorTest, RejectsWithTheFieldPath) {
  smoke::v1::Scenario s = TwoRooms();
  smoke::v1::Room extra;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(GetParam().mutation, &extra));
  s.mutable_room()->MergeFrom(extra);
  const absl::Status st = scenario::ValidateScenario(s);
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(st.message().substr(0, GetParam().field.size()), GetParam().field) << st.message();
}

const BadBuilding kBadBuildings[] = {
    {"DuplicateSpace", R"pb(spaces { name: "a" box_m { min_m {} max_m { x: 1 y: 1 z: 1 } } })pb",
     "room.spaces[2].name: duplicate"},
    {"SpaceNameNotAColumn",
     R"pb(spaces { name: "a b" box_m { min_m {} max_m { x: 1 y: 1 z: 1 } } })pb",
     "room.spaces[2].name: only"},
    {"SpaceOutsideTheRoom",
     R"pb(spaces { name: "c" box_m { min_m {} max_m { x: 9 y: 1 z: 1 } } })pb",
     "room.spaces[2].box_m.max_m.x"},
    {"SpaceCoversNoCentre",
     R"pb(spaces { name: "c" box_m { min_m {} max_m { x: 0.1 y: 1 z: 1 } } })pb",
     "room.spaces[2].box_m: covers no cell centre"},
    {"InternalOpeningInsideASpace",
     R"pb(openings {
            name: "hole"
            kind: OPENING_KIND_DOOR
            box_m { min_m {} max_m { x: 1 y: 1 z: 1 } }
          })pb",
     "room.openings[2].box_m: holds no inner-wall cell"},
    {"WallOpeningBehindTheInnerWall",
     R"pb(openings {
            name: "blocked"
            kind: OPENING_KIND_WINDOW
            wall: WALL_CEILING
            u_min_m: 1.5
            u_max_m: 1.75
            v_min_m: 0
            v_max_m: 1.5
          })pb",
     "room.openings[2]: solids fill every cell behind it"},
};

INSTANTIATE_TEST_SUITE_P(EveryRule, BuildingValidatorTest, ::testing::ValuesIn(kBadBuildings),
                         [](const ::testing::TestParamInfo<BadBuilding>& param_info) {
                           return param_info.param.name;
                         });

TEST(BuildingValidatorTest, ProbeInTheWallBetweenSpacesIsRejected) {
  smoke::v1::Scenario s = TwoRooms();
  s.mutable_probes(0)->mutable_position_m()->set_x(1.6);
  s.mutable_probes(0)->mutable_position_m()->set_y(1.4);
  EXPECT_THAT(scenario::ValidateScenario(s),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "probes[0].position_m: in a wall between spaces (solid cell)"));
  s.mutable_probes(0)->mutable_position_m()->set_y(0.5);
  s.mutable_probes(0)->mutable_position_m()->set_z(0.75);
  EXPECT_THAT(scenario::ValidateScenario(s),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "probes[0].position_m: in an internal opening (a cell of no space)"));
}

TEST(BuildingValidatorTest, TheTwoRoomsAreValid) {
  EXPECT_THAT(scenario::ValidateScenario(TwoRooms()), IsOk());
}

class BuildingSimulationTest : public ::testing::TestWithParam<smoke::v1::Backend> {
 protected:
  // Runs the two rooms for `t_s` with the door open or shut, and reads them.
  RoomObservation RunFor(double t_s, bool door_open) {
    smoke::v1::Scenario s = TwoRooms();
    s.mutable_settings()->set_backend(GetParam());
    s.mutable_room()->mutable_openings(0)->set_open(door_open);
    absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(s);
    EXPECT_THAT(sim, IsOk());
    if (!sim.ok()) return {};
    EXPECT_THAT((*sim)->RunUntil(t_s), IsOk());
    RoomObserver observer(s.probes(), (*sim)->cells());
    absl::StatusOr<RoomObservation> seen = observer.Observe(**sim);
    EXPECT_THAT(seen, IsOk());
    return seen.ok() ? *seen : RoomObservation{};
  }
};

TEST_P(BuildingSimulationTest, SmokeFillsTheFireRoomAndSpillsThroughTheOpenDoorOnly) {
  const RoomObservation open = RunFor(20.0, true);
  const RoomObservation shut = RunFor(20.0, false);
  ASSERT_EQ(open.spaces.size(), 2u);
  ASSERT_EQ(shut.spaces.size(), 2u);
  // Shut: room b stays clear, and every particle is in room a.
  EXPECT_EQ(shut.spaces[1].soot_kg, 0.0);
  EXPECT_DOUBLE_EQ(shut.spaces[1].layer_height_m, 1.5);
  double count_b = 0.0;
  for (const ProfileLayer& layer : shut.spaces[1].profile) count_b += layer.particles_per_cell;
  EXPECT_EQ(count_b, 0.0);
  double count_b_open = 0.0;
  for (const ProfileLayer& layer : open.spaces[1].profile) count_b_open += layer.particles_per_cell;
  // Open: smoke has crossed, and room b's upper half holds more of it than its lower half.
  EXPECT_GT(count_b_open, 0.0);
  const std::vector<ProfileLayer>& b = open.spaces[1].profile;
  ASSERT_EQ(b.size(), 6u);
  EXPECT_GT(b[4].particles_per_cell + b[5].particles_per_cell,
            b[0].particles_per_cell + b[1].particles_per_cell);
  // The fire room's layer is lower than the room it spills into.
  EXPECT_LT(open.spaces[0].layer_height_m, open.spaces[1].layer_height_m);
  // A space's profile lies in its own layers; the probe in b reads only b.
  EXPECT_DOUBLE_EQ(open.spaces[1].profile.front().y_m, 0.125);
  ASSERT_EQ(shut.probes.size(), 1u);
  EXPECT_EQ(shut.probes[0].particles_per_cell, 0.0);
}

TEST_P(BuildingSimulationTest, ClosingADoorOnSmokeMovesItOutAndTheRoomRestores) {
  smoke::v1::Scenario s = TwoRooms();
  s.mutable_settings()->set_backend(GetParam());
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  ASSERT_THAT(sim->RunUntil(15.0), IsOk());
  ASSERT_THAT(sim->SetOpening("door", false), IsOk());
  // Closing the door moved the smoke in it out: every particle is in a free cell.
  ParticleSet particles;
  ASSERT_THAT(sim->solver().ReadParticles(&particles), IsOk());
  ASSERT_GT(particles.size(), 0u);
  for (size_t p = 0; p < particles.size(); ++p) {
    ASSERT_EQ(sim->cells().TypeAt(particles.x[p], particles.y[p], particles.z[p]), CellType::kFree)
        << p;
  }
  ASSERT_THAT(sim->RunUntil(15.5), IsOk());
  SMOKE_ASSERT_OK_AND_ASSIGN(SimulationState state, sim->SaveState());
  ASSERT_EQ(state.interfaces_m.size(), 2u);
  smoke::v1::SavedSimulation proto;
  StateToProto(state, &proto);
  SMOKE_ASSERT_OK_AND_ASSIGN(SimulationState back, StateFromProto(proto, 1 << 20));
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> again, Simulation::Restore(s, back));
  EXPECT_EQ(again->interface_height_m(0), sim->interface_height_m(0));
  EXPECT_EQ(again->interface_height_m(1), sim->interface_height_m(1));
  ASSERT_THAT(sim->RunUntil(16.0), IsOk());
  ASSERT_THAT(again->RunUntil(16.0), IsOk());
  EXPECT_EQ(again->counters().alive, sim->counters().alive);
}

TEST_P(BuildingSimulationTest, AFireOnACellBoundaryKeepsItsSmokeUnderItsOwnCeiling) {
  // Two storeys: "low" under a one-cell slab at y 1.0-1.2, "high" over it, no opening; a fire
  // standing 0.4 m up in "low", on a cell boundary that 0.4 / 0.2 rounds below in double
  // precision. Nothing may reach the slab or "high".
  absl::StatusOr<smoke::v1::Scenario> s = scenario::ParseScenarioText(R"pb(
    room {
      size_m { x: 1.4 y: 2.2 z: 1.4 }
      cell_size_m: 0.2
      spaces { name: "low" box_m { min_m {} max_m { x: 1.4 y: 1.0 z: 1.4 } } }
      spaces { name: "high" box_m { min_m { y: 1.2 } max_m { x: 1.4 y: 2.2 z: 1.4 } } }
    }
    settings { seed: 2 }
    fires {
      name: "chair"
      position_m { x: 0.7 y: 0.4 z: 0.7 }
      area_m2: 0.04
      hrr { steady { hrr_kw: 10 ramp_s: 1 } }
      ignited: true
    }
  )pb", "slab");
  ASSERT_THAT(s, IsOk());
  s->mutable_settings()->set_backend(GetParam());
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(*s));
  ParticleSet particles;
  for (int step = 0; step < 100; ++step) {
    ASSERT_THAT(sim->Step(), IsOk());
    ASSERT_THAT(sim->solver().ReadParticles(&particles), IsOk());
    for (size_t p = 0; p < particles.size(); ++p) {
      ASSERT_LT(particles.y[p], 1.0f) << "step " << step << ", particle " << particles.id[p];
    }
  }
  EXPECT_GT(particles.size(), 0u);
}

TEST_P(BuildingSimulationTest, TheDoorAndTheWindowPassTheSmokeThatCrossesThem) {
  smoke::v1::Scenario s = TwoRooms();
  s.mutable_settings()->set_backend(GetParam());
  s.mutable_room()->mutable_openings(1)->set_open(true);  // the window out of room b
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<Simulation> sim, Simulation::Create(s));
  RoomObserver observer(s.probes(), sim->cells());
  int64_t door_out = 0, door_in = 0, window_out = 0, window_in = 0;
  double door_max_kg_per_s = 0.0;
  for (double t = 1.0; t <= 40.0; t += 1.0) {
    ASSERT_THAT(sim->RunUntil(t), IsOk());
    SMOKE_ASSERT_OK_AND_ASSIGN(RoomObservation seen, observer.Observe(*sim));
    ASSERT_EQ(seen.openings.size(), 2u);
    EXPECT_EQ(seen.openings[0].name, "door");
    door_out += seen.openings[0].out_particles;
    door_in += seen.openings[0].in_particles;
    window_out += seen.openings[1].out_particles;
    window_in += seen.openings[1].in_particles;
    EXPECT_NEAR(seen.openings[0].out_kg_per_s,
                static_cast<double>(seen.openings[0].out_particles) * sim->soot_per_particle_kg(),
                1e-15);
    door_max_kg_per_s = std::max(door_max_kg_per_s, seen.openings[0].out_kg_per_s);
  }
  // Smoke goes from the fire room "a" (the door's space_a) into "b", and some of it back.
  EXPECT_GT(door_out, 0);
  EXPECT_GT(door_max_kg_per_s, 0.0);
  EXPECT_LT(door_in, door_out);
  // Nothing comes in from the outside; what left the room left through the window, which only
  // "b" has. A particle born and gone within one second is never seen, so a few may be missed.
  EXPECT_EQ(window_in, 0);
  const int64_t exited = sim->counters().exited;
  EXPECT_GT(exited, 0);
  EXPECT_LE(window_out, exited);
  EXPECT_GE(window_out, exited * 95 / 100);
  // Room b holds what came through the door less what went back and out of the window (those
  // standing in the door's own cells at the last reading still count for the room they left).
  ParticleSet particles;
  ASSERT_THAT(sim->solver().ReadParticles(&particles), IsOk());
  int64_t in_b = 0, in_door = 0;
  for (size_t p = 0; p < particles.size(); ++p) {
    const int space = sim->cells().SpaceAt(particles.x[p], particles.y[p], particles.z[p]);
    in_b += space == 1 ? 1 : 0;
    in_door += space < 0 ? 1 : 0;
  }
  EXPECT_LE(std::abs(door_out - door_in - window_out - in_b), in_door + (exited - window_out));
}

INSTANTIATE_TEST_SUITE_P(AllBackends, BuildingSimulationTest,
                         ::testing::Values(smoke::v1::BACKEND_REFERENCE, smoke::v1::BACKEND_CPU),
                         [](const ::testing::TestParamInfo<smoke::v1::Backend>& param_info) {
                           return param_info.param == smoke::v1::BACKEND_REFERENCE ? "reference" : "cpu";
                         });

}  // namespace
}  // namespace smoke::sim
