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
  EXPECT_DOUBLE_EQ(door.width_m, 1.0);  // the centres 1.5625 .. 2.4375 m: eight cells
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

// A wall open from floor to ceiling makes the vent flow one-dimensional: the flux through the
// plane after cell column i is the source of the columns up to it, Q (i + 1) / nx, so column
// i's velocity (the mean of its two faces) is Q / A (i + 1/2) / nx along the wall's normal.
TEST(CellMapTest, VentFlowCarriesTheSourceToTheOpeningAsAPotentialFlow) {
  smoke::v1::Room room = MakeRoom(2.0, 1.0, 1.0, 0.25);  // 8 x 4 x 4 cells
  AddOpening(&room, "wall", smoke::v1::WALL_X_MAX, 0.0, 1.0, 0.0, 1.0, true);
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(room));
  ASSERT_TRUE(map.has_outflow());
  EXPECT_EQ(map.OutflowVelocity(map.Index(7, 2, 2))[0], 0.0f) << "no flow before a flux is set";
  const uint64_t version = map.flow_version();
  const double q = 0.3;  // m^3/s through the 1 m^2 wall
  map.SetVentFlux(q);
  EXPECT_GT(map.flow_version(), version);
  EXPECT_DOUBLE_EQ(map.vent_flux_m3_per_s(), q);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 4; ++j) {
      for (int k = 0; k < 4; ++k) {
        const float* v = map.OutflowVelocity(map.Index(i, j, k));
        EXPECT_NEAR(v[0], q * (i + 0.5) / 8.0, 1e-5) << i << " " << j << " " << k;
        EXPECT_NEAR(v[1], 0.0, 1e-6);
        EXPECT_NEAR(v[2], 0.0, 1e-6);
      }
    }
  }
  // The field scales with the flux; the same flux again changes nothing.
  const uint64_t set = map.flow_version();
  map.SetVentFlux(q);
  EXPECT_EQ(map.flow_version(), set);
  map.SetVentFlux(2.0 * q);
  EXPECT_NEAR(map.OutflowVelocity(map.Index(7, 2, 2))[0], 2.0 * q * 7.5 / 8.0, 1e-5);
  // Closing the wall stops the flow at once; a NaN or negative flux is none.
  ASSERT_THAT(map.SetOpening("wall", false), IsOk());
  EXPECT_EQ(map.OutflowVelocity(map.Index(7, 2, 2))[0], 0.0f);
  map.SetVentFlux(q);
  EXPECT_EQ(map.OutflowVelocity(map.Index(7, 2, 2))[0], 0.0f) << "closed: nowhere to go";
  ASSERT_THAT(map.SetOpening("wall", true), IsOk());
  map.SetVentFlux(std::nan(""));
  EXPECT_EQ(map.OutflowVelocity(map.Index(7, 2, 2))[0], 0.0f);
  map.SetVentFlux(q);
  EXPECT_NEAR(map.OutflowVelocity(map.Index(7, 2, 2))[0], q * 7.5 / 8.0, 1e-5);
}

TEST(CellMapTest, VentFlowDrawsTheRoomTowardsTheOpenPartAboveTheNeutralPlane) {
  smoke::v1::Room room = MakeRoom(4.0, 3.0, 4.0, 0.125);
  AddOpening(&room, "door", smoke::v1::WALL_X_MAX, 1.5625, 2.4375, 0.0, 2.0, true);
  AddOpening(&room, "vent", smoke::v1::WALL_CEILING, 1.0, 1.5, 1.0, 1.5, true);
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(room));
  map.SetNeutralPlane(0, 1.0);  // rows 0..7 of the door take the inflow, 8..15 are open
  map.SetVentFlux(1.0);
  const auto v = [&](int i, int j, int k) { return map.OutflowVelocity(map.Index(i, j, k)); };
  // In front of the open part the gas leaves outward, faster the nearer the door.
  EXPECT_GT(v(31, 12, 16)[0], 0.5f);  // 1 m^3/s through 0.875 m x 1 m
  EXPECT_GT(v(31, 12, 16)[0], v(29, 12, 16)[0]);
  EXPECT_GT(v(29, 12, 16)[0], v(20, 12, 16)[0]);
  EXPECT_GT(v(20, 12, 16)[0], 0.0f);
  // Gas in front of the inflow part is drawn up towards the open part, not out through it.
  EXPECT_GT(v(31, 4, 16)[1], 0.0f);
  // Gas under the ceiling flows down towards the door's open part, not out of the ceiling vent
  // (only side-wall openings drain the layer).
  EXPECT_LT(v(31, 23, 16)[1], 0.0f);
  EXPECT_GT(v(10, 23, 10)[0], 0.0f);
  // Beside the door the flow converges on it.
  EXPECT_GT(v(31, 12, 4)[2], 0.0f);
  EXPECT_LT(v(31, 12, 28)[2], 0.0f);
  // Moving the plane re-solves: with the whole door open the gas in front of its foot leaves.
  map.SetNeutralPlane(0, -std::numeric_limits<double>::infinity());
  map.SetVentFlux(1.0);
  EXPECT_GT(v(31, 1, 16)[0], 0.0f);
}

TEST(CellMapTest, VentFlowStaysWithinItsCap) {
  smoke::v1::Room room = MakeRoom(2.0, 1.0, 1.0, 0.25);
  AddOpening(&room, "slot", smoke::v1::WALL_X_MAX, 0.25, 0.5, 0.25, 0.5, true);  // one cell
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(room));
  map.SetOutflowSpeedCap(0.5);
  map.SetVentFlux(10.0);  // 160 m/s through the slot uncapped
  float fastest = 0.0f;
  for (int64_t i = 0; i < map.padded_cells(); ++i) {
    for (int a = 0; a < 3; ++a) {
      ASSERT_TRUE(std::isfinite(map.OutflowVelocity(i)[a])) << i;
      fastest = std::max(fastest, std::fabs(map.OutflowVelocity(i)[a]));
    }
  }
  EXPECT_FLOAT_EQ(fastest, 0.5f);
  map.SetOutflowSpeedCap(std::nan(""));
  map.SetVentFlux(5.0);
  EXPECT_EQ(map.OutflowVelocity(map.Index(7, 1, 1))[0], 0.0f)
      << "a NaN cap stops the flow rather than lifting the cap";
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
  const uint64_t before = map.flow_version();
  map.SetCeilingJets({{2.0, 2.0, 100.0, 3.0}}, 10.0);
  EXPECT_GT(map.flow_version(), before);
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
  const uint64_t set = map.flow_version();
  map.SetCeilingJets({{2.0, 2.0, 100.0, 3.0}}, 10.0);
  EXPECT_EQ(map.flow_version(), set);
  map.SetCeilingJets({{2.0, 2.0, 100.0, 3.0}}, 0.2);
  EXPECT_GT(map.flow_version(), set);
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
