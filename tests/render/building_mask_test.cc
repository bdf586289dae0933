// BuildingMask (the rule from a room's geometry to solid cells) and ExposedFaces (which of their
// faces the renderer draws), on a two-space building with a door between the spaces, a window to
// the outside and an obstacle. No GL: plain values.
#include "client/render/building_mask.h"

#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "client/render/building_mesh.h"
#include "gtest/gtest.h"
#include "tests/render/render_test_util.h"
#include "tests/support/status_matchers.h"

namespace smoke::render {
namespace {

using ::smoke::render::testing::TwoSpaceRoomInfo;
using ::smoke::testing::StatusIs;

BuildingMask MaskOf(const smoke::v1::RoomInfo& info) {
  absl::StatusOr<BuildingMask> mask = BuildingMask::FromRoomInfo(info);
  EXPECT_TRUE(mask.ok()) << mask.status();
  return mask.ok() ? *std::move(mask) : BuildingMask::WholeRoom({1.0f, 1.0f, 1.0f});
}

// Total area of the drawn faces, per (kind, face).
std::map<std::pair<CellKind, Face>, double> AreaOf(const std::vector<BuildingQuad>& quads) {
  std::map<std::pair<CellKind, Face>, double> area;
  for (const BuildingQuad& q : quads) {
    double a = 1.0;
    for (size_t axis = 0; axis < 3; ++axis) {
      const double side = static_cast<double>(q.max_m[axis] - q.min_m[axis]);
      if (side > 0.0) a *= side;
    }
    area[{q.kind, q.face}] += a;
  }
  return area;
}

TEST(BuildingMaskTest, SpacesAreAirAndTheCellsBetweenThemWall) {
  const BuildingMask mask = MaskOf(TwoSpaceRoomInfo(/*door_open=*/true, /*window_open=*/false));
  EXPECT_EQ(mask.cells(), (std::array<int, 3>{16, 8, 8}));
  EXPECT_EQ(mask.At(2, 3, 3), CellKind::kAir);   // west
  EXPECT_EQ(mask.At(12, 3, 6), CellKind::kAir);  // east
  // The column x in [1.75, 2] (i = 7) lies in no space: wall, over the door's height too.
  for (int j = 0; j < 8; ++j) EXPECT_EQ(mask.At(7, j, 0), CellKind::kWall) << j;
  EXPECT_EQ(mask.At(7, 6, 3), CellKind::kWall);  // above the door (centre y 1.625 > 1.5)
  EXPECT_EQ(mask.At(6, 3, 3), CellKind::kAir);   // the last west cell (centre x 1.625)
  EXPECT_EQ(mask.At(8, 3, 3), CellKind::kAir);   // the first east cell (centre x 2.125)
  // The solid's cells, and the air above it.
  EXPECT_EQ(mask.At(10, 0, 1), CellKind::kObstacle);
  EXPECT_EQ(mask.At(11, 1, 2), CellKind::kObstacle);
  EXPECT_EQ(mask.At(11, 2, 2), CellKind::kAir);
  // The hull: floor under the grid, ceiling over it, walls round it.
  EXPECT_EQ(mask.At(3, -1, 3), CellKind::kFloor);
  EXPECT_EQ(mask.At(3, 8, 3), CellKind::kCeiling);
  EXPECT_EQ(mask.At(-1, 3, 3), CellKind::kWall);
  EXPECT_EQ(mask.At(3, 3, 8), CellKind::kWall);
  EXPECT_EQ(mask.At(16, 1, 3), CellKind::kWall);     // beside the window
  EXPECT_EQ(mask.At(-2, 3, 3), CellKind::kOutside);  // beyond the hull
  // Hull thickness: one cell of 0.25 m.
  EXPECT_FLOAT_EQ(mask.Edge(0, -1), -0.25f);
  EXPECT_FLOAT_EQ(mask.Edge(0, 16), 4.0f);
  EXPECT_FLOAT_EQ(mask.Edge(0, 17), 4.25f);
}

TEST(BuildingMaskTest, AnInternalOpeningIsAirWhenOpenAndAPaneWhenClosed) {
  const BuildingMask open = MaskOf(TwoSpaceRoomInfo(true, false));
  const BuildingMask closed = MaskOf(TwoSpaceRoomInfo(false, false));
  // The door's cells: i = 7, j in [0, 6), k in {3, 4}.
  for (int j = 0; j < 6; ++j) {
    for (int k = 3; k <= 4; ++k) {
      EXPECT_EQ(open.At(7, j, k), CellKind::kAir) << j << " " << k;
      EXPECT_EQ(closed.At(7, j, k), CellKind::kDoor) << j << " " << k;
    }
  }
  // Beside it the wall stays.
  EXPECT_EQ(open.At(7, 2, 2), CellKind::kWall);
  EXPECT_EQ(open.At(7, 2, 5), CellKind::kWall);
  // The spaces either side are air whatever the door.
  EXPECT_EQ(closed.At(6, 2, 3), CellKind::kAir);
  EXPECT_EQ(closed.At(8, 2, 3), CellKind::kAir);
  ASSERT_EQ(open.openings().size(), 2u);
  EXPECT_EQ(open.openings()[0].name, "door");
  EXPECT_TRUE(open.openings()[0].internal);
  EXPECT_TRUE(open.openings()[0].open);
  EXPECT_FALSE(closed.openings()[0].open);
  EXPECT_FALSE(open == closed);
}

TEST(BuildingMaskTest, AnOpeningToTheOutsideOpensHullCells) {
  const BuildingMask shut = MaskOf(TwoSpaceRoomInfo(true, false));
  const BuildingMask open = MaskOf(TwoSpaceRoomInfo(true, true));
  for (int j = 2; j < 6; ++j) {
    for (int k = 2; k < 6; ++k) {
      EXPECT_EQ(shut.At(16, j, k), CellKind::kWindow) << j << " " << k;
      EXPECT_EQ(open.At(16, j, k), CellKind::kOutside) << j << " " << k;
    }
  }
  EXPECT_EQ(open.At(15, 3, 3), CellKind::kAir);  // the interior cell behind it is untouched
  EXPECT_EQ(open.At(16, 6, 3), CellKind::kWall);
  EXPECT_FALSE(open.openings()[1].internal);
  EXPECT_FLOAT_EQ(open.openings()[1].min_m[0], 4.0f);
  EXPECT_FLOAT_EQ(open.openings()[1].max_m[0], 4.25f);
}

TEST(BuildingMaskTest, AnOpeningTheStatusDoesNotListIsClosed) {
  smoke::v1::RoomInfo info = TwoSpaceRoomInfo(true, true);
  info.mutable_status()->clear_openings();
  const BuildingMask mask = MaskOf(info);
  EXPECT_EQ(mask.At(7, 1, 3), CellKind::kDoor);
  EXPECT_EQ(mask.At(16, 3, 3), CellKind::kWindow);
}

TEST(BuildingMaskTest, WithoutGeometryTheWholeGridIsOneSpace) {
  smoke::v1::RoomInfo info = TwoSpaceRoomInfo(true, true);
  info.clear_geometry();  // an older server
  const BuildingMask mask = MaskOf(info);
  for (int k = 0; k < 8; ++k) {
    for (int j = 0; j < 8; ++j) {
      for (int i = 0; i < 16; ++i) ASSERT_EQ(mask.At(i, j, k), CellKind::kAir) << i << j << k;
    }
  }
  EXPECT_EQ(mask.At(7, -1, 3), CellKind::kFloor);
  EXPECT_TRUE(mask.openings().empty());
}

TEST(BuildingMaskTest, BadRoomInfoIsInvalidArgumentAndNamed) {
  smoke::v1::RoomInfo info = TwoSpaceRoomInfo(true, true);
  info.set_nx(0);
  EXPECT_THAT(BuildingMask::FromRoomInfo(info),
              StatusIs(absl::StatusCode::kInvalidArgument, "room_info.nx"));
  info = TwoSpaceRoomInfo(true, true);
  info.set_cell_size_m(-1.0);
  EXPECT_THAT(BuildingMask::FromRoomInfo(info),
              StatusIs(absl::StatusCode::kInvalidArgument, "room_info.cell_size_m"));
  info = TwoSpaceRoomInfo(true, true);
  info.set_nx(4096);
  info.set_ny(4096);
  EXPECT_THAT(BuildingMask::FromRoomInfo(info),
              StatusIs(absl::StatusCode::kInvalidArgument, "exceeds"));
  info = TwoSpaceRoomInfo(true, true);
  info.mutable_geometry()->mutable_solids(0)->mutable_max_m()->set_y(
      std::numeric_limits<double>::quiet_NaN());
  EXPECT_THAT(BuildingMask::FromRoomInfo(info),
              StatusIs(absl::StatusCode::kInvalidArgument, "room_info.geometry.solids[0]"));
}

TEST(BuildingMeshTest, AnObstacleShowsItsTopAndSidesAndNotItsBase) {
  const auto area = AreaOf(ExposedFaces(MaskOf(TwoSpaceRoomInfo(true, false))));
  const auto at = [&area](CellKind kind, Face face) {
    const auto it = area.find({kind, face});
    return it == area.end() ? 0.0 : it->second;
  };
  for (Face face : {Face::kPlusY, Face::kMinusX, Face::kPlusX, Face::kMinusZ, Face::kPlusZ}) {
    EXPECT_NEAR(at(CellKind::kObstacle, face), 0.25, 1e-6) << static_cast<int>(face);
  }
  EXPECT_EQ(at(CellKind::kObstacle, Face::kMinusY), 0.0);
  // The floor shows where air is above it: the whole 4 x 2 m but under the inner wall (0.25 x 2,
  // less the open door's 0.25 x 0.5) and the obstacle (0.5 x 0.5).
  EXPECT_NEAR(at(CellKind::kFloor, Face::kPlusY), 8.0 - 0.5 + 0.125 - 0.25, 1e-6);
  // The ceiling's underside over the air of the top layer: all but the inner wall's top.
  EXPECT_NEAR(at(CellKind::kCeiling, Face::kMinusY), 8.0 - 0.5, 1e-6);
  // Facing +x: the west hull's inside (2 x 2 m) and the inner wall's east side less the door
  // (2 x 2 less 1.5 x 0.5); facing -x: the inner wall's west side and the east hull's inside
  // less the closed window (1 x 1, a window pane).
  EXPECT_NEAR(at(CellKind::kWall, Face::kPlusX), 4.0 + 4.0 - 0.75, 1e-6);
  EXPECT_NEAR(at(CellKind::kWall, Face::kMinusX), 4.0 - 0.75 + 4.0 - 1.0, 1e-6);
  // The closed window is a pane on the hull's inner side only.
  EXPECT_NEAR(at(CellKind::kWindow, Face::kMinusX), 1.0, 1e-6);
  EXPECT_EQ(at(CellKind::kWindow, Face::kPlusX), 0.0);
}

TEST(BuildingMeshTest, AClosedDoorIsAPaneOnBothSidesAndAnOpenOneLeavesJambs) {
  const auto closed = AreaOf(ExposedFaces(MaskOf(TwoSpaceRoomInfo(false, false))));
  const auto open = AreaOf(ExposedFaces(MaskOf(TwoSpaceRoomInfo(true, false))));
  const auto at = [](const std::map<std::pair<CellKind, Face>, double>& area, CellKind kind,
                     Face face) {
    const auto it = area.find({kind, face});
    return it == area.end() ? 0.0 : it->second;
  };
  EXPECT_NEAR(at(closed, CellKind::kDoor, Face::kMinusX), 0.75, 1e-6);
  EXPECT_NEAR(at(closed, CellKind::kDoor, Face::kPlusX), 0.75, 1e-6);
  EXPECT_EQ(at(closed, CellKind::kDoor, Face::kPlusY), 0.0);  // the wall is above it
  EXPECT_EQ(at(open, CellKind::kDoor, Face::kMinusX), 0.0);
  // Open: the jambs (0.25 deep x 1.5 high, one facing each way along z) and the lintel's
  // underside (0.25 x 0.5) are wall faces the closed door hid.
  EXPECT_NEAR(at(open, CellKind::kWall, Face::kPlusZ) - at(closed, CellKind::kWall, Face::kPlusZ),
              0.375, 1e-6);
  EXPECT_NEAR(at(open, CellKind::kWall, Face::kMinusZ) - at(closed, CellKind::kWall, Face::kMinusZ),
              0.375, 1e-6);
  EXPECT_NEAR(at(open, CellKind::kWall, Face::kMinusY) - at(closed, CellKind::kWall, Face::kMinusY),
              0.125, 1e-6);
}

TEST(BuildingMeshTest, WallTopsShowUnderTheCeilingAndTheHullsOutsideNever) {
  const BuildingMask mask = MaskOf(TwoSpaceRoomInfo(true, false));
  const std::vector<BuildingQuad> quads = ExposedFaces(mask);
  double wall_top = 0.0;
  for (const BuildingQuad& q : quads) {
    // Nothing faces out of the hull: no -x face at the hull's outer x, and so on.
    const int f = static_cast<int>(q.face);
    const auto axis = static_cast<size_t>(f / 2);
    const float outer = f % 2 == 1 ? mask.Edge(static_cast<int>(axis), mask.cells()[axis] + 1)
                                   : mask.Edge(static_cast<int>(axis), -1);
    EXPECT_NE(q.min_m[axis], outer) << "face " << f;
    if (q.kind == CellKind::kWall && q.face == Face::kPlusY) {
      EXPECT_FLOAT_EQ(q.min_m[1], 2.0f);
      wall_top += static_cast<double>((q.max_m[0] - q.min_m[0]) * (q.max_m[2] - q.min_m[2]));
    }
  }
  // The hull's ring (4.5 x 2.5 less 4 x 2) and the inner wall (0.25 x 2).
  EXPECT_NEAR(wall_top, 4.5 * 2.5 - 4.0 * 2.0 + 0.25 * 2.0, 1e-5);
  // Merged: a handful of quads, not one per cell face.
  EXPECT_LT(quads.size(), 80u);
}

TEST(BuildingMeshTest, TheWholeRoomIsAFloorFourWallsAndACeiling) {
  auto area = AreaOf(ExposedFaces(BuildingMask::WholeRoom({8.0f, 3.0f, 6.0f})));
  const auto at = [&area](CellKind kind, Face face) { return area[std::pair{kind, face}]; };
  EXPECT_NEAR(at(CellKind::kFloor, Face::kPlusY), 48.0, 1e-4);
  EXPECT_NEAR(at(CellKind::kCeiling, Face::kMinusY), 48.0, 1e-4);
  EXPECT_NEAR(at(CellKind::kWall, Face::kPlusX), 18.0, 1e-4);   // the x = 0 wall's inside
  EXPECT_NEAR(at(CellKind::kWall, Face::kMinusZ), 24.0, 1e-4);  // the z = 6 wall's inside
}

}  // namespace
}  // namespace smoke::render
