#include "server/scenario/mesh_import.h"

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/scenario/scenario_loader.h"
#include "server/scenario/scenario_validator.h"
#include "server/sim/cell_map.h"
#include "smoke/v1/scenario.pb.h"
#include "tests/support/status_matchers.h"

namespace smoke::scenario {
namespace {

using smoke::testing::IsOk;
using smoke::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::IsEmpty;

namespace fs = std::filesystem;

using Cell = std::tuple<int, int, int>;
using Point = std::array<double, 3>;

// OBJ text built box by box (indices are global and 1-based in OBJ).
class ObjWriter {
 public:
  // A box from `lo` to `hi` as an object of its own: 8 vertices, 6 quads (triangulated by
  // assimp). `skip_face` >= 0 leaves that face out, which opens the box.
  ObjWriter& Box(const std::string& name, const Point& lo, const Point& hi, int skip_face = -1) {
    absl::StrAppend(&text_, "o ", name, "\n");
    for (int v = 0; v < 8; ++v) {
      absl::StrAppend(&text_, "v ", (v & 1) ? hi[0] : lo[0], " ", (v & 2) ? hi[1] : lo[1], " ",
                      (v & 4) ? hi[2] : lo[2], "\n");
    }
    constexpr int kFaces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                  {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (int f = 0; f < 6; ++f) {
      if (f == skip_face) continue;
      absl::StrAppend(&text_, "f");
      for (int c : kFaces[f]) absl::StrAppend(&text_, " ", next_ + c);
      absl::StrAppend(&text_, "\n");
    }
    next_ += 8;
    return *this;
  }
  // An octahedron |x - c| + |y - c| + |z - c| <= r, as one object.
  ObjWriter& Octahedron(const std::string& name, const Point& c, double r) {
    absl::StrAppend(&text_, "o ", name, "\n");
    for (int axis = 0; axis < 3; ++axis) {
      for (double sign : {1.0, -1.0}) {
        Point p = c;
        p[static_cast<size_t>(axis)] += sign * r;
        absl::StrAppend(&text_, "v ", p[0], " ", p[1], " ", p[2], "\n");
      }
    }
    // Vertices: 0 +x, 1 -x, 2 +y, 3 -y, 4 +z, 5 -z.
    for (int x : {0, 1}) {
      for (int y : {2, 3}) {
        for (int z : {4, 5}) {
          absl::StrAppend(&text_, "f ", next_ + x, " ", next_ + y, " ", next_ + z, "\n");
        }
      }
    }
    next_ += 6;
    return *this;
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
  int next_ = 1;
};

smoke::v1::Room RoomWithMesh(const std::string& data, const std::string& format = "obj",
                             double size_m = 2.0, double cell_m = 0.25) {
  smoke::v1::Room room;
  room.mutable_size_m()->set_x(size_m);
  room.mutable_size_m()->set_y(size_m);
  room.mutable_size_m()->set_z(size_m);
  room.set_cell_size_m(cell_m);
  room.mutable_mesh()->set_data(data);
  room.mutable_mesh()->set_format(format);
  return room;
}

// The interior cells the room's obstacles make solid, by CellMap's own rule.
std::set<Cell> SolidCells(const smoke::v1::Room& room) {
  std::set<Cell> cells;
  absl::StatusOr<smoke::sim::CellMap> map = smoke::sim::CellMap::Build(room);
  EXPECT_THAT(map, IsOk());
  if (!map.ok()) return cells;
  for (int k = 0; k < map->nz(); ++k) {
    for (int j = 0; j < map->ny(); ++j) {
      for (int i = 0; i < map->nx(); ++i) {
        if (map->Type(map->Index(i, j, k)) == smoke::sim::CellType::kSolid) cells.emplace(i, j, k);
      }
    }
  }
  return cells;
}

// The cells of an n^3 grid of cell size h whose centre satisfies `inside`.
template <typename Inside>
std::set<Cell> CellsWhere(int n, double h, Inside inside) {
  std::set<Cell> cells;
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        if (inside((i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h)) cells.emplace(i, j, k);
      }
    }
  }
  return cells;
}

std::set<Cell> CentresInBox(int n, double h, const Point& lo, const Point& hi) {
  return CellsWhere(n, h, [&](double x, double y, double z) {
    return x > lo[0] && x < hi[0] && y > lo[1] && y < hi[1] && z > lo[2] && z < hi[2];
  });
}

std::set<Cell> Union(std::set<Cell> a, const std::set<Cell>& b) {
  a.insert(b.begin(), b.end());
  return a;
}

TEST(MeshImportTest, ClosedCubeBecomesOneBoxOfTheCellsInside) {
  smoke::v1::Room room =
      RoomWithMesh(ObjWriter().Box("cube", {0.5, 0.5, 0.5}, {1.5, 1.5, 1.5}).text());
  SMOKE_ASSERT_OK_AND_ASSIGN(MeshImportReport report, ResolveMesh(&room, ""));
  EXPECT_TRUE(report.had_mesh);
  EXPECT_EQ(report.triangles, 12);
  EXPECT_EQ(report.solids, 1);
  EXPECT_THAT(report.open_meshes, IsEmpty());
  EXPECT_EQ(report.solid_cells, 64);
  EXPECT_EQ(report.boxes, 1);
  EXPECT_FALSE(room.has_mesh());
  ASSERT_EQ(room.obstacles_size(), 1);
  EXPECT_EQ(room.obstacles(0).min_m().x(), 0.5);
  EXPECT_EQ(room.obstacles(0).max_m().z(), 1.5);
  EXPECT_EQ(SolidCells(room), CentresInBox(8, 0.25, {0.5, 0.5, 0.5}, {1.5, 1.5, 1.5}));
}

TEST(MeshImportTest, OffGridCubeHoldsExactlyTheCentresInsideIt) {
  const Point lo = {0.3, 0.55, 0.1}, hi = {1.1, 1.4, 1.9};
  smoke::v1::Room room = RoomWithMesh(ObjWriter().Box("cube", lo, hi).text());
  SMOKE_ASSERT_OK_AND_ASSIGN(MeshImportReport report, ResolveMesh(&room, ""));
  const std::set<Cell> expected = CentresInBox(8, 0.25, lo, hi);
  EXPECT_EQ(expected.size(), 3u * 4u * 8u);  // x 0.375-0.875, y 0.625-1.375, z 0.125-1.875
  EXPECT_EQ(SolidCells(room), expected);
  EXPECT_EQ(report.solid_cells, 96);
  EXPECT_EQ(report.boxes, 1);
}

TEST(MeshImportTest, OpenBoxIsSkippedAndNamed) {
  smoke::v1::Room room = RoomWithMesh(ObjWriter()
                                          .Box("no_lid", {0.25, 0.25, 0.25}, {0.75, 0.75, 0.75}, 1)
                                          .Box("cube", {1.0, 1.0, 1.0}, {1.5, 1.5, 1.5})
                                          .text());
  SMOKE_ASSERT_OK_AND_ASSIGN(MeshImportReport report, ResolveMesh(&room, ""));
  EXPECT_THAT(report.open_meshes, ElementsAre("no_lid"));
  EXPECT_EQ(report.solids, 1);
  EXPECT_EQ(report.triangles, 10 + 12);
  EXPECT_EQ(SolidCells(room), CentresInBox(8, 0.25, {1.0, 1.0, 1.0}, {1.5, 1.5, 1.5}));
}

TEST(MeshImportTest, OnlyOpenMeshesGiveNoObstacles) {
  smoke::v1::Room room =
      RoomWithMesh(ObjWriter().Box("no_floor", {0.25, 0.25, 0.25}, {0.75, 0.75, 0.75}, 2).text());
  SMOKE_ASSERT_OK_AND_ASSIGN(MeshImportReport report, ResolveMesh(&room, ""));
  EXPECT_THAT(report.open_meshes, ElementsAre("no_floor"));
  EXPECT_EQ(report.solids, 0);
  EXPECT_EQ(report.boxes, 0);
  EXPECT_EQ(room.obstacles_size(), 0);
  EXPECT_FALSE(room.has_mesh());
}

TEST(MeshImportTest, OverlappingCubesAreUnitedNotCancelled) {
  const Point a_lo = {0.25, 0.25, 0.25}, a_hi = {1.25, 1.25, 1.25};
  const Point b_lo = {0.75, 0.75, 0.75}, b_hi = {1.75, 1.75, 1.75};
  smoke::v1::Room room = RoomWithMesh(ObjWriter().Box("a", a_lo, a_hi).Box("b", b_lo, b_hi).text());
  SMOKE_ASSERT_OK_AND_ASSIGN(MeshImportReport report, ResolveMesh(&room, ""));
  EXPECT_EQ(report.solids, 2);
  const std::set<Cell> expected =
      Union(CentresInBox(8, 0.25, a_lo, a_hi), CentresInBox(8, 0.25, b_lo, b_hi));
  EXPECT_EQ(SolidCells(room), expected);
  EXPECT_EQ(report.solid_cells, static_cast<int64_t>(expected.size()));
  // Merged runs, not cells: far fewer boxes than the 2 x 64 - 8 cells.
  EXPECT_LE(report.boxes, 8);
}

TEST(MeshImportTest, SeparateCubesGiveOneBoxEach) {
  smoke::v1::Room room = RoomWithMesh(ObjWriter()
                                          .Box("a", {0.0, 0.0, 0.0}, {0.5, 2.0, 0.5})
                                          .Box("b", {1.5, 0.0, 1.0}, {2.0, 1.0, 2.0})
                                          .text());
  SMOKE_ASSERT_OK_AND_ASSIGN(MeshImportReport report, ResolveMesh(&room, ""));
  EXPECT_EQ(report.boxes, 2);
  EXPECT_EQ(report.solid_cells, 2 * 8 * 2 + 2 * 4 * 4);
}

TEST(MeshImportTest, ZUpMeshIsTurnedOntoY) {
  // Mesh (x, y, z) -> room (x, z, -y): mesh y in [-1.5, -0.5] is room z in [0.5, 1.5], mesh
  // z in [0, 0.5] is room y in [0, 0.5].
  smoke::v1::Room room =
      RoomWithMesh(ObjWriter().Box("c", {1.0, -1.5, 0.0}, {1.5, -0.5, 0.5}).text());
  room.mutable_mesh()->set_up_axis(smoke::v1::UP_AXIS_Z);
  SMOKE_ASSERT_OK_AND_ASSIGN(MeshImportReport report, ResolveMesh(&room, ""));
  EXPECT_EQ(SolidCells(room), CentresInBox(8, 0.25, {1.0, 0.0, 0.5}, {1.5, 0.5, 1.5}));
  EXPECT_EQ(report.boxes, 1);
}

TEST(MeshImportTest, RotatedZUpCubeFillsItsDiamond) {
  // A unit cube turned 45 degrees about the mesh's z (the room's y), centred on (1, _, 1):
  // its footprint is |x - 1| + |z - 1| < 1 / sqrt(2); room y in [0.3, 1.3].
  const double r = 1.0 / std::sqrt(2.0);
  std::string obj = "o turned\n";
  for (int v = 0; v < 8; ++v) {
    const double angle = std::numbers::pi / 2.0 * (v % 4);
    // Mesh y = -room z: the diamond's centre at room z = 1 is mesh y = -1.
    absl::StrAppend(&obj, "v ", 1.0 + r * std::cos(angle), " ", -1.0 + r * std::sin(angle), " ",
                    v < 4 ? 0.3 : 1.3, "\n");
  }
  obj += "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 4 8 5 1\n";
  smoke::v1::Room room = RoomWithMesh(obj);
  room.mutable_mesh()->set_up_axis(smoke::v1::UP_AXIS_Z);
  SMOKE_ASSERT_OK_AND_ASSIGN(MeshImportReport report, ResolveMesh(&room, ""));
  EXPECT_EQ(report.solids, 1);
  EXPECT_EQ(SolidCells(room), CellsWhere(8, 0.25, [&](double x, double y, double z) {
              return std::abs(x - 1.0) + std::abs(z - 1.0) < r && y > 0.3 && y < 1.3;
            }));
}

TEST(MeshImportTest, ScaleAndOffsetPlaceTheMesh) {
  // A 100 x 100 x 100 cube in centimetres, moved to (0.5, 0, 0.25) m.
  smoke::v1::Room room = RoomWithMesh(ObjWriter().Box("cm", {0, 0, 0}, {100, 100, 100}).text());
  room.mutable_mesh()->set_scale(0.01);
  room.mutable_mesh()->mutable_offset_m()->set_x(0.5);
  room.mutable_mesh()->mutable_offset_m()->set_z(0.25);
  SMOKE_ASSERT_OK_AND_ASSIGN(MeshImportReport report, ResolveMesh(&room, ""));
  EXPECT_EQ(SolidCells(room), CentresInBox(8, 0.25, {0.5, 0.0, 0.25}, {1.5, 1.0, 1.25}));
  EXPECT_EQ(report.boxes, 1);
}

TEST(MeshImportTest, RaysThroughVerticesAndEdgesCountOnce) {
  // An octahedron whose vertices and edges lie on rows of cell centres: every ray through its
  // middle passes two vertices where four faces meet, others run through edges. A crossing
  // counted twice would flip the parity and leave a streak of solid cells to the room's edge.
  const Point c = {1.125, 1.125, 1.125};
  smoke::v1::Room room = RoomWithMesh(ObjWriter().Octahedron("oct", c, 0.5).text());
  SMOKE_ASSERT_OK_AND_ASSIGN(MeshImportReport report, ResolveMesh(&room, ""));
  EXPECT_EQ(report.solids, 1);
  const auto distance = [&](double x, double y, double z) {
    return std::abs(x - c[0]) + std::abs(y - c[1]) + std::abs(z - c[2]);
  };
  const std::set<Cell> solid = SolidCells(room);
  // Centres on the surface (distance exactly 0.5) may go either way; no other may.
  const std::set<Cell> inside = CellsWhere(8, 0.25, [&](double x, double y, double z) {
    return distance(x, y, z) < 0.5 - 1e-9;
  });
  const std::set<Cell> inside_or_on = CellsWhere(8, 0.25, [&](double x, double y, double z) {
    return distance(x, y, z) < 0.5 + 1e-9;
  });
  for (const Cell& cell : inside) EXPECT_TRUE(solid.count(cell)) << std::get<0>(cell);
  for (const Cell& cell : solid) EXPECT_TRUE(inside_or_on.count(cell)) << std::get<0>(cell);
  EXPECT_EQ(inside.size(), 7u);  // the centre cell and its six neighbours
}

TEST(MeshImportTest, SolidsOutsideTheRoomAreClipped) {
  smoke::v1::Room room = RoomWithMesh(ObjWriter().Box("big", {-1, 1.5, -1}, {3, 5, 3}).text());
  SMOKE_ASSERT_OK_AND_ASSIGN(MeshImportReport report, ResolveMesh(&room, ""));
  EXPECT_EQ(report.solid_cells, 8 * 2 * 8);
  EXPECT_EQ(report.boxes, 1);
  EXPECT_EQ(room.obstacles(0).max_m().x(), 2.0);
  smoke::v1::Scenario scenario;
  *scenario.mutable_room() = room;
  EXPECT_THAT(ValidateScenario(scenario), IsOk());
}

TEST(MeshImportTest, SecondCallDoesNothing) {
  smoke::v1::Room room = RoomWithMesh(ObjWriter().Box("cube", {0.5, 0.5, 0.5}, {1, 1, 1}).text());
  ASSERT_THAT(ResolveMesh(&room, ""), IsOk());
  const std::string once = room.SerializeAsString();
  SMOKE_ASSERT_OK_AND_ASSIGN(MeshImportReport again, ResolveMesh(&room, ""));
  EXPECT_FALSE(again.had_mesh);
  EXPECT_EQ(room.SerializeAsString(), once);
}

// The 168-byte buffer of a glTF cube [0.5, 1.5]^3: 8 float positions, 36 u16 indices.
std::string GltfCubeBuffer() {
  std::string buffer;
  for (int v = 0; v < 8; ++v) {
    const float p[3] = {(v & 1) ? 1.5f : 0.5f, (v & 2) ? 1.5f : 0.5f, (v & 4) ? 1.5f : 0.5f};
    buffer.append(reinterpret_cast<const char*>(p), sizeof(p));
  }
  constexpr uint16_t kIndices[36] = {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4,
                                     2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
  buffer.append(reinterpret_cast<const char*>(kIndices), sizeof(kIndices));
  return buffer;
}

// A glTF 2.0 text whose one buffer is at `uri`.
std::string GltfCube(const std::string& uri) {
  return absl::StrCat(
      R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)",
      R"("meshes":[{"name":"gl_cube","primitives":[{"attributes":{"POSITION":0},"indices":1}]}],)",
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":8,"type":"VEC3",)",
      R"("min":[0.5,0.5,0.5],"max":[1.5,1.5,1.5]},)",
      R"({"bufferView":1,"componentType":5123,"count":36,"type":"SCALAR"}],)",
      R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":96},)",
      R"({"buffer":0,"byteOffset":96,"byteLength":72}],)",
      R"("buffers":[{"byteLength":168,"uri":")",
      uri, R"("}]})");
}

TEST(MeshImportTest, EmbeddedGltfCubeMatchesTheObjOne) {
  smoke::v1::Room room = RoomWithMesh(
      GltfCube(absl::StrCat("data:application/octet-stream;base64,",
                            absl::Base64Escape(GltfCubeBuffer()))),
      "gltf");
  SMOKE_ASSERT_OK_AND_ASSIGN(MeshImportReport report, ResolveMesh(&room, ""));
  EXPECT_EQ(report.solids, 1);
  EXPECT_EQ(report.triangles, 12);
  EXPECT_EQ(report.boxes, 1);
  EXPECT_EQ(SolidCells(room), CentresInBox(8, 0.25, {0.5, 0.5, 0.5}, {1.5, 1.5, 1.5}));
}

// ---- errors ---------------------------------------------------------------------------------

TEST(MeshImportErrorTest, BytesAssimpCannotParse) {
  smoke::v1::Room room = RoomWithMesh("this is not a mesh", "glb");
  EXPECT_THAT(ResolveMesh(&room, ""), StatusIs(absl::StatusCode::kInvalidArgument,
                                               "room.mesh.data: assimp cannot read it as glb: "));
  EXPECT_TRUE(room.has_mesh());  // unchanged
  EXPECT_EQ(room.obstacles_size(), 0);
}

TEST(MeshImportErrorTest, TextWithoutTriangles) {
  smoke::v1::Room room = RoomWithMesh("# only a comment\nv 0 0 0\n");
  EXPECT_THAT(ResolveMesh(&room, ""), StatusIs(absl::StatusCode::kInvalidArgument, "room.mesh"));
}

TEST(MeshImportErrorTest, NanVertex) {
  smoke::v1::Room room = RoomWithMesh("o bad\nv nan 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                      "f 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n");
  EXPECT_THAT(ResolveMesh(&room, ""),
              StatusIs(absl::StatusCode::kInvalidArgument, "must be finite"));
  EXPECT_TRUE(room.has_mesh());
}

TEST(MeshImportErrorTest, ScaleMustBePositive) {
  smoke::v1::Room room = RoomWithMesh(ObjWriter().Box("c", {0, 0, 0}, {1, 1, 1}).text());
  room.mutable_mesh()->set_scale(0.0);
  EXPECT_THAT(ResolveMesh(&room, ""), StatusIs(absl::StatusCode::kInvalidArgument,
                                               "room.mesh.scale: must be finite and > 0, got 0"));
  room.mutable_mesh()->set_scale(std::nan(""));
  EXPECT_THAT(ResolveMesh(&room, ""),
              StatusIs(absl::StatusCode::kInvalidArgument, "room.mesh.scale"));
}

TEST(MeshImportErrorTest, OffsetMustBeFinite) {
  smoke::v1::Room room = RoomWithMesh(ObjWriter().Box("c", {0, 0, 0}, {1, 1, 1}).text());
  room.mutable_mesh()->mutable_offset_m()->set_y(INFINITY);
  EXPECT_THAT(ResolveMesh(&room, ""),
              StatusIs(absl::StatusCode::kInvalidArgument, "room.mesh.offset_m.y: must be finite"));
}

TEST(MeshImportErrorTest, HugeScaleLeavesTheCoordinateRange) {
  smoke::v1::Room room = RoomWithMesh(ObjWriter().Box("c", {0, 0, 0}, {1, 1, 1}).text());
  room.mutable_mesh()->set_scale(1e300);
  EXPECT_THAT(ResolveMesh(&room, ""),
              StatusIs(absl::StatusCode::kInvalidArgument, "in the room frame"));
}

TEST(MeshImportErrorTest, DataNeedsAFormat) {
  smoke::v1::Room room = RoomWithMesh(ObjWriter().Box("c", {0, 0, 0}, {1, 1, 1}).text(), "");
  EXPECT_THAT(ResolveMesh(&room, ""),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "room.mesh.format: required with room.mesh.data"));
  room.mutable_mesh()->set_format("stl");
  EXPECT_THAT(ResolveMesh(&room, ""),
              StatusIs(absl::StatusCode::kInvalidArgument, "room.mesh.format: must be obj"));
}

TEST(MeshImportErrorTest, NoSource) {
  smoke::v1::Room room = RoomWithMesh("");
  room.mutable_mesh()->clear_data();
  EXPECT_THAT(ResolveMesh(&room, "."),
              StatusIs(absl::StatusCode::kInvalidArgument, "room.mesh: set path or data"));
}

TEST(MeshImportErrorTest, PathWithoutAFolderIsRefused) {
  smoke::v1::Room room = RoomWithMesh("");
  room.mutable_mesh()->set_path("/etc/passwd.obj");
  EXPECT_THAT(ResolveMesh(&room, ""),
              StatusIs(absl::StatusCode::kInvalidArgument, "room.mesh.path: "));
}

TEST(MeshImportErrorTest, RoomWithoutAGrid) {
  smoke::v1::Room room = RoomWithMesh(ObjWriter().Box("c", {0, 0, 0}, {1, 1, 1}).text());
  room.set_cell_size_m(0.0);
  EXPECT_THAT(ResolveMesh(&room, ""),
              StatusIs(absl::StatusCode::kInvalidArgument, "room.mesh: needs a grid"));
}

TEST(MeshImportErrorTest, ValidatorRefusesAnUnresolvedMesh) {
  smoke::v1::Scenario scenario;
  *scenario.mutable_room() = RoomWithMesh(ObjWriter().Box("c", {0, 0, 0}, {1, 1, 1}).text());
  EXPECT_THAT(ValidateScenario(scenario),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "room.mesh: not resolved; load the scenario with LoadScenarioFile or call "
                       "ResolveMesh"));
}

// ---- files ----------------------------------------------------------------------------------

class MeshFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           absl::StrCat("mesh_import_test_", info->name(), "_", getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "levels");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& contents) {
    const fs::path path = dir_ / name;
    std::ofstream out(path, std::ios::binary);
    out << contents;
    return path.string();
  }

  fs::path dir_;
};

TEST_F(MeshFileTest, MissingFileIsNotFound) {
  smoke::v1::Room room = RoomWithMesh("");
  room.mutable_mesh()->set_path("levels/none.obj");
  room.mutable_mesh()->clear_format();
  EXPECT_THAT(ResolveMesh(&room, dir_.string()),
              StatusIs(absl::StatusCode::kNotFound,
                       absl::StrCat("room.mesh.path: ", dir_.string(), "/levels/none.obj")));
}

TEST_F(MeshFileTest, UnknownExtensionNeedsAFormat) {
  Write("levels/level.stl", ObjWriter().Box("c", {0, 0, 0}, {1, 1, 1}).text());
  smoke::v1::Room room = RoomWithMesh("", "");
  room.mutable_mesh()->set_path("levels/level.stl");
  EXPECT_THAT(ResolveMesh(&room, dir_.string()),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "room.mesh.path: the extension \"stl\" is not obj"));
  room.mutable_mesh()->set_format("obj");  // an OBJ file with another name
  EXPECT_THAT(ResolveMesh(&room, dir_.string()), IsOk());
}

TEST_F(MeshFileTest, LoaderResolvesThePathRelativeToTheScenarioFile) {
  Write("levels/level.OBJ", ObjWriter()
                                .Box("table", {0.5, 0.0, 0.5}, {1.5, 0.75, 1.0})
                                .Box("no_lid", {0.0, 0.0, 1.5}, {0.5, 0.5, 2.0}, 1)
                                .text());
  const std::string scenario = Write("scenario.textproto", R"pb(
    name: "mesh"
    room {
      size_m { x: 2 y: 2 z: 2 }
      cell_size_m: 0.25
      mesh { path: "levels/level.OBJ" }
    }
    probes { name: "p" position_m { x: 1 y: 1.5 z: 1 } }
  )pb");
  MeshImportReport report;
  SMOKE_ASSERT_OK_AND_ASSIGN(smoke::v1::Scenario loaded, LoadScenarioFile(scenario, &report));
  EXPECT_FALSE(loaded.room().has_mesh());
  EXPECT_TRUE(report.had_mesh);
  EXPECT_EQ(report.solids, 1);
  EXPECT_THAT(report.open_meshes, ElementsAre("no_lid"));
  EXPECT_EQ(report.boxes, 1);
  EXPECT_EQ(SolidCells(loaded.room()), CentresInBox(8, 0.25, {0.5, 0.0, 0.5}, {1.5, 0.75, 1.0}));
}

TEST_F(MeshFileTest, MeshBytesNeverMakeItReadAFile) {
  // A glTF whose buffer is a file beside it: the mesh is read from memory, and every other file
  // is refused, so a mesh sent over RPC cannot read the server's disk.
  const std::string bin = Write("levels/cube.bin", GltfCubeBuffer());
  smoke::v1::Room room = RoomWithMesh(GltfCube(bin), "gltf");
  EXPECT_THAT(ResolveMesh(&room, ""),
              StatusIs(absl::StatusCode::kInvalidArgument, "room.mesh.data: assimp cannot read"));
  // And from a file: the same, the mesh file alone is read.
  Write("levels/cube.gltf", GltfCube("cube.bin"));
  room.mutable_mesh()->set_path("levels/cube.gltf");
  EXPECT_THAT(ResolveMesh(&room, dir_.string()),
              StatusIs(absl::StatusCode::kInvalidArgument, "room.mesh.path: assimp cannot read"));
}

TEST_F(MeshFileTest, LoaderPrefixesMeshErrorsWithTheScenarioPath) {
  const std::string scenario = Write("scenario.textproto", R"pb(
    room {
      size_m { x: 2 y: 2 z: 2 }
      cell_size_m: 0.25
      mesh { path: "levels/missing.obj" }
    }
  )pb");
  EXPECT_THAT(LoadScenarioFile(scenario),
              StatusIs(absl::StatusCode::kNotFound, absl::StrCat(scenario, ": room.mesh.path: ")));
}

}  // namespace
}  // namespace smoke::scenario
