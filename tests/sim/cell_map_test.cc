#include "server/sim/cell_map.h"

#include <cmath>
#include <limits>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/physics/plume.h"
#include "tests/sim/sim_test_util.h"
#include "tests/support/status_matchers.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::AddOpening;
using ::smoke::testing::IsOk;
using ::smoke::testing::MakeRoom;
using ::smoke::testing::StatusIs;

TEST(CellMapTest, InteriorIsFreeAndEveryHaloCellSolid) {
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(MakeRoom(4.0, 3.0, 4.0, 0.125)));
  EXPECT_EQ(map.nx(), 32);
  EXPECT_EQ(map.ny(), 24);
  EXPECT_EQ(map.nz(), 32);
  int64_t free_cells = 0;
  for (int64_t i = 0; i < map.padded_cells(); ++i) {
    const CellCoord c = map.CoordOf(i);
    const bool inside = c.i >= 0 && c.i < 32 && c.j >= 0 && c.j < 24 && c.k >= 0 && c.k < 32;
    EXPECT_EQ(map.Type(i), inside ? CellType::kFree : CellType::kSolid) << i;
    free_cells += inside;
  }
  EXPECT_EQ(free_cells, map.interior_cells());
}

TEST(CellMapTest, CellOfFloorsAndClampsOutsidePositions) {
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(MakeRoom(1.0, 1.0, 1.0, 0.25)));
  EXPECT_EQ(map.CellOf(0.0f, 0.26f, 0.99f), (CellCoord{0, 1, 3}));
  EXPECT_EQ(map.CellOf(-0.1f, 1.0f, 0.5f), (CellCoord{-1, 4, 2}));
  EXPECT_EQ(map.CellOf(-100.0f, 100.0f, 0.5f), (CellCoord{-3, 6, 2}));
  EXPECT_EQ(map.TypeAt(NAN, 0.5f, 0.5f), CellType::kSolid);
  EXPECT_EQ(map.CoordOf(map.Index(2, 1, 3)), (CellCoord{2, 1, 3}));
}

TEST(CellMapTest, ObstacleCellsAreSolid) {
  smoke::v1::Room room = MakeRoom(2.0, 2.0, 2.0, 0.5);
  smoke::v1::Box* table = room.add_obstacles();
  table->mutable_min_m()->set_x(0.0);
  table->mutable_min_m()->set_y(0.0);
  table->mutable_min_m()->set_z(0.0);
  table->mutable_max_m()->set_x(1.0);
  table->mutable_max_m()->set_y(0.5);
  table->mutable_max_m()->set_z(1.0);
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(room));
  EXPECT_EQ(map.TypeAt(0.3f, 0.2f, 0.3f), CellType::kSolid);
  EXPECT_EQ(map.TypeAt(0.7f, 0.2f, 0.7f), CellType::kSolid);
  EXPECT_EQ(map.TypeAt(1.2f, 0.2f, 0.3f), CellType::kFree);
  EXPECT_EQ(map.TypeAt(0.3f, 0.7f, 0.3f), CellType::kFree);
}

TEST(CellMapTest, OpenDoorCarvesThroughEveryHaloLayerAndCloses) {
  smoke::v1::Room room = MakeRoom(4.0, 3.0, 4.0, 0.125);
  // 0.875 m wide, 2 m high, centred on z = 2 in the x = 4 wall.
  AddOpening(&room, "door", smoke::v1::WALL_X_MAX, 1.5625, 2.4375, 0.0, 2.0, true);
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(room));
  for (int layer = 0; layer < CellMap::kHalo; ++layer) {
    EXPECT_EQ(map.Type(map.Index(32 + layer, 0, 16)), CellType::kOpen);
    EXPECT_EQ(map.Type(map.Index(32 + layer, 15, 13)), CellType::kOpen);
    EXPECT_EQ(map.Type(map.Index(32 + layer, 16, 16)), CellType::kSolid);  // above the door
    EXPECT_EQ(map.Type(map.Index(32 + layer, 5, 11)), CellType::kSolid);   // beside it
  }
  EXPECT_EQ(map.Type(map.Index(-1, 0, 16)), CellType::kSolid);  // the other wall
  const uint64_t version = map.version();
  ASSERT_THAT(map.SetOpening("door", false), IsOk());
  EXPECT_EQ(map.Type(map.Index(32, 0, 16)), CellType::kSolid);
  EXPECT_GT(map.version(), version);
  absl::StatusOr<bool> open = map.IsOpen("door");
  ASSERT_TRUE(open.ok());
  EXPECT_FALSE(*open);
  EXPECT_THAT(map.SetOpening("window", true), StatusIs(absl::StatusCode::kNotFound, "window"));
}

TEST(CellMapTest, NeutralPlaneTurnsTheLowerPartOfASideOpeningIntoInflowWall) {
  smoke::v1::Room room = MakeRoom(4.0, 3.0, 4.0, 0.125);
  AddOpening(&room, "door", smoke::v1::WALL_X_MAX, 1.5625, 2.4375, 0.0, 2.0, true);
  AddOpening(&room, "vent", smoke::v1::WALL_CEILING, 1.0, 1.5, 1.0, 1.5, true);
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(room));
  ASSERT_EQ(map.openings().size(), 2u);
  const CellMap::OpeningGeometry& door = map.openings()[0];
  EXPECT_TRUE(door.side_wall);
  EXPECT_DOUBLE_EQ(door.sill_m, 0.0);
  EXPECT_DOUBLE_EQ(door.head_m, 2.0);
  EXPECT_FALSE(map.openings()[1].side_wall);

  const uint64_t version = map.version();
  map.SetNeutralPlane(0, 0.9);  // rows 0..6 (centres up to 0.8125 m) take the inflow
  EXPECT_GT(map.version(), version);
  for (int layer = 0; layer < CellMap::kHalo; ++layer) {
    EXPECT_EQ(map.Type(map.Index(32 + layer, 6, 16)), CellType::kSolid);
    EXPECT_EQ(map.Type(map.Index(32 + layer, 7, 16)), CellType::kOpen);
    EXPECT_EQ(map.Type(map.Index(32 + layer, 15, 16)), CellType::kOpen);
  }
  const uint64_t same = map.version();
  map.SetNeutralPlane(0, 0.92);  // the same cells: nothing changes
  EXPECT_EQ(map.version(), same);
  // Closing and re-opening keeps the split; -infinity opens the whole door again.
  ASSERT_THAT(map.SetOpening("door", false), IsOk());
  EXPECT_EQ(map.Type(map.Index(32, 10, 16)), CellType::kSolid);
  ASSERT_THAT(map.SetOpening("door", true), IsOk());
  EXPECT_EQ(map.Type(map.Index(32, 3, 16)), CellType::kSolid);
  EXPECT_EQ(map.Type(map.Index(32, 10, 16)), CellType::kOpen);
  map.SetNeutralPlane(0, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(map.Type(map.Index(32, 0, 16)), CellType::kOpen);
  // A ceiling vent has no neutral plane.
  map.SetNeutralPlane(1, 10.0);
  EXPECT_EQ(map.Type(map.Index(8, 24, 8)), CellType::kOpen);
}

TEST(CellMapTest, HotSmokeFlowsOutAboveTheNeutralPlaneAtTheOrificeVelocity) {
  smoke::v1::Room room = MakeRoom(4.0, 3.0, 4.0, 0.125);
  AddOpening(&room, "door", smoke::v1::WALL_X_MAX, 1.5625, 2.4375, 0.0, 2.0, true);
  AddOpening(&room, "window", smoke::v1::WALL_Z_MIN, 1.0, 2.0, 1.0, 2.0, false);
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(room));
  ASSERT_TRUE(map.has_outflow());
  const auto vx = [&](int i, int j, int k) { return map.OutflowVelocity(map.Index(i, j, k))[0]; };
  EXPECT_EQ(vx(31, 12, 16), 0.0f) << "no push until a plane and a temperature are set";
  const uint64_t version = map.version();
  map.SetNeutralPlane(0, 1.0, 1.2);  // Tu = 1.2 Ta
  EXPECT_GT(map.version(), version);
  // Row 12 (centre 1.5625 m) in front of the door, half its width deep (0.4375 m: four rows of
  // 0.125 m, rounded): +x, outward.
  const double expected = 0.7 * std::sqrt(2.0 * 9.81 * 0.5625 * (1.2 - 1.0));  // hot gas leaving
  for (int i = 28; i <= 31; ++i) EXPECT_NEAR(vx(i, 12, 16), expected, 1e-6) << "i " << i;
  EXPECT_EQ(vx(27, 12, 16), 0.0f) << "beyond the outflow depth";
  EXPECT_EQ(map.OutflowVelocity(map.Index(31, 12, 16))[1], 0.0f);
  EXPECT_EQ(map.OutflowVelocity(map.Index(31, 12, 16))[2], 0.0f);
  EXPECT_EQ(vx(31, 6, 16), 0.0f) << "below the plane: inflow, no push";
  EXPECT_EQ(vx(31, 12, 8), 0.0f) << "beside the door";
  EXPECT_GT(vx(31, 15, 16), vx(31, 12, 16)) << "faster higher up";
  // Closing the door stops the flow; re-opening restores it; ambient smoke is not pushed.
  ASSERT_THAT(map.SetOpening("door", false), IsOk());
  EXPECT_EQ(vx(31, 12, 16), 0.0f);
  ASSERT_THAT(map.SetOpening("door", true), IsOk());
  EXPECT_NEAR(vx(31, 12, 16), expected, 1e-6);
  map.SetNeutralPlane(0, 1.0, 1.0);
  EXPECT_EQ(vx(31, 12, 16), 0.0f);
  // The closed window (z = 0 wall) pushes nothing, along -z when open.
  map.SetNeutralPlane(1, 1.0, 1.2);
  EXPECT_EQ(map.OutflowVelocity(map.Index(12, 12, 0))[2], 0.0f);
  ASSERT_THAT(map.SetOpening("window", true), IsOk());
  EXPECT_LT(map.OutflowVelocity(map.Index(12, 12, 0))[2], 0.0f);
  // The 1 m window draws from 0.5 m deep (four rows), the depth following its own width.
  EXPECT_LT(map.OutflowVelocity(map.Index(12, 12, 3))[2], 0.0f);
  EXPECT_EQ(map.OutflowVelocity(map.Index(12, 12, 4))[2], 0.0f);
}

TEST(CellMapTest, OutflowSpeedStaysWithinItsCap) {
  smoke::v1::Room room = MakeRoom(4.0, 3.0, 4.0, 0.125);
  AddOpening(&room, "door", smoke::v1::WALL_X_MAX, 1.5625, 2.4375, 0.0, 2.0, true);
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(room));
  map.SetOutflowSpeedCap(1.0);
  map.SetNeutralPlane(0, 0.5, 2.0);  // Tu = 2 Ta: up to 0.7 sqrt(2 g 1.44) = 3.7 m/s
  const auto vx = [&](int j) { return map.OutflowVelocity(map.Index(31, j, 16))[0]; };
  const double slow = 0.7 * std::sqrt(2.0 * 9.81 * (0.5625 - 0.5) * 1.0);  // row 4: 0.78 m/s
  EXPECT_NEAR(vx(4), slow, 1e-6) << "under the cap";
  EXPECT_FLOAT_EQ(vx(15), 1.0f) << "capped";
  map.SetOutflowSpeedCap(std::nan(""));
  map.SetNeutralPlane(0, 0.6, 2.0);
  EXPECT_EQ(vx(15), 0.0f) << "a NaN cap stops the push rather than lifting the cap";
}

TEST(CellMapTest, ANarrowOpeningDrawsFromOneRowAtLeast) {
  smoke::v1::Room room = MakeRoom(2.0, 2.0, 2.0, 0.25);
  AddOpening(&room, "slot", smoke::v1::WALL_X_MIN, 0.75, 1.0, 1.0, 2.0, true);  // one cell wide
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(room));
  map.SetNeutralPlane(0, 1.0, 1.2);
  EXPECT_LT(map.OutflowVelocity(map.Index(0, 6, 3))[0], 0.0f) << "the row at the wall";
  EXPECT_EQ(map.OutflowVelocity(map.Index(1, 6, 3))[0], 0.0f) << "0.125 m rounds to that row";
}

TEST(CellMapTest, CeilingVentUsesXAndZ) {
  smoke::v1::Room room = MakeRoom(2.0, 2.0, 2.0, 0.5);
  AddOpening(&room, "vent", smoke::v1::WALL_CEILING, 0.0, 0.5, 1.5, 2.0, true);
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(room));
  EXPECT_EQ(map.Type(map.Index(0, 4, 3)), CellType::kOpen);
  EXPECT_EQ(map.Type(map.Index(1, 4, 3)), CellType::kSolid);
}

TEST(CellMapTest, CeilingJetRunsRadiallyOutwardUnderTheCeilingOnly) {
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(MakeRoom(4.0, 3.0, 4.0, 0.25)));
  EXPECT_FALSE(map.has_ceiling_jet());
  map.SetCeilingJets({{2.0, 2.0, 100.0, 3.0}}, 10.0);  // ignored: not enabled
  EXPECT_FALSE(map.has_ceiling_jet());
  map.EnableCeilingJets();
  ASSERT_TRUE(map.has_ceiling_jet());
  const uint64_t before = map.version();
  map.SetCeilingJets({{2.0, 2.0, 100.0, 3.0}}, 10.0);
  EXPECT_GT(map.version(), before);
  // The top row (centre 0.125 m below the ceiling, inside the 0.3 m jet): 1 - 0.125 / 0.3 of
  // Alpert's speed, pointing away from the axis. Cell (12, 11, 8): centre (3.125, 2.875, 2.125).
  const float* v = map.CeilingJetVelocity(map.Index(12, 11, 8));
  const double dx = 1.125, dz = 0.125, r = std::hypot(dx, dz);
  const double u = (1.0 - 0.125 / 0.3) * physics::CeilingJetVelocityMPerS(100.0, 3.0, r);
  EXPECT_NEAR(v[0], u * dx / r, 1e-5);
  EXPECT_NEAR(v[1], u * dz / r, 1e-5);
  // The mirror cell across the axis flows the other way.
  const float* w = map.CeilingJetVelocity(map.Index(3, 11, 7));
  EXPECT_NEAR(w[0], -v[0], 1e-5);
  EXPECT_NEAR(w[1], -v[1], 1e-5);
  // The second row's centre, 0.375 m down, lies below the jet.
  const float* below = map.CeilingJetVelocity(map.Index(12, 10, 8));
  EXPECT_EQ(below[0], 0.0f);
  EXPECT_EQ(below[1], 0.0f);
  // The same sources again change nothing; a capped field never exceeds its cap.
  const uint64_t set = map.version();
  map.SetCeilingJets({{2.0, 2.0, 100.0, 3.0}}, 10.0);
  EXPECT_EQ(map.version(), set);
  map.SetCeilingJets({{2.0, 2.0, 100.0, 3.0}}, 0.2);
  EXPECT_GT(map.version(), set);
  for (int k = 0; k < map.nz(); ++k) {
    for (int i = 0; i < map.nx(); ++i) {
      const float* c = map.CeilingJetVelocity(map.Index(i, 11, k));
      EXPECT_LE(std::fabs(c[0]), 0.2f);
      EXPECT_LE(std::fabs(c[1]), 0.2f);
    }
  }
  // No source, no jet anywhere.
  map.SetCeilingJets({}, 10.0);
  EXPECT_EQ(map.CeilingJetVelocity(map.Index(12, 11, 8))[0], 0.0f);
}

TEST(CellMapTest, RejectsBadRoomsWithTheField) {
  EXPECT_THAT(CellMap::Build(MakeRoom(-1.0, 3.0, 4.0, 0.1)),
              StatusIs(absl::StatusCode::kInvalidArgument, "room.size_m.x"));
  EXPECT_THAT(CellMap::Build(MakeRoom(4.0, 3.0, 4.0, 0.0)),
              StatusIs(absl::StatusCode::kInvalidArgument, "room.cell_size_m"));
  EXPECT_THAT(CellMap::Build(MakeRoom(100.0, 30.0, 100.0, 0.05)),
              StatusIs(absl::StatusCode::kInvalidArgument, "exceeds the limit"));
  smoke::v1::Room room = MakeRoom(2.0, 2.0, 2.0, 0.5);
  AddOpening(&room, "slit", smoke::v1::WALL_X_MIN, 0.1, 0.2, 0.1, 0.2, true);
  EXPECT_THAT(CellMap::Build(room),
              StatusIs(absl::StatusCode::kInvalidArgument, "room.openings[0]"));
}

}  // namespace
}  // namespace smoke::sim
