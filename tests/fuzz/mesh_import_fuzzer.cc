// libFuzzer target: a room's mesh from untrusted bytes (room.mesh.data, what a CreateRoom RPC
// carries) through ResolveMesh (server/scenario/mesh_import.h) on a small room.
//
// Input: the first byte picks the format (its value mod 3: obj, gltf, fbx), whether the mesh is
// Z up ((value / 3) mod 2) and its scale ((value / 6) mod 2: 1 or 0.5); the other bytes are the
// file. The harness checks ResolveMesh's promises:
//   * on success the mesh is gone, exactly report.boxes boxes were appended, each on cell
//     boundaries inside the room, disjoint, together report.solid_cells cells; the room
//     validates, its CellMap has exactly those solid cells, and a second call does nothing;
//   * on failure the code is InvalidArgument or ResourceExhausted, the message starts with
//     "room.mesh", and the room is unchanged.
// Any broken promise traps (a crash for libFuzzer). assimp itself is not instrumented (Debian's
// build): a memory error inside it shows only when it crashes. Its leaks are suppressed: Debian's
// assimp 5.2.5 leaks the meshes its OBJ importer has built when a later face's vertex index is
// out of range (assimp issue #4131, OSS-Fuzz 26036; fixed upstream by pull request #5645, after
// 5.2.5), which the fuzzer finds within seconds. Our own code's leaks are still reported.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include <sanitizer/lsan_interface.h>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "server/scenario/mesh_import.h"
#include "server/scenario/scenario_validator.h"
#include "server/sim/cell_map.h"
#include "smoke/v1/scenario.pb.h"

namespace {

constexpr double kRoomM = 2.0;
constexpr double kCellM = 0.25;
constexpr int kCells = 8;  // per axis

void Require(bool promise) {
  if (!promise) __builtin_trap();
}

smoke::v1::Room SmallRoom(uint8_t selector, const uint8_t* data, size_t size) {
  static constexpr const char* kFormats[3] = {"obj", "gltf", "fbx"};
  smoke::v1::Room room;
  room.mutable_size_m()->set_x(kRoomM);
  room.mutable_size_m()->set_y(kRoomM);
  room.mutable_size_m()->set_z(kRoomM);
  room.set_cell_size_m(kCellM);
  smoke::v1::MeshGeometry* mesh = room.mutable_mesh();
  mesh->set_data(reinterpret_cast<const char*>(data), size);
  mesh->set_format(kFormats[selector % 3]);
  if ((selector / 3) % 2 == 1) mesh->set_up_axis(smoke::v1::UP_AXIS_Z);
  if ((selector / 6) % 2 == 1) mesh->set_scale(0.5);
  return room;
}

// A box face on a cell boundary: a whole number of cells from 0.
int CellOf(double m) {
  const double cells = m / kCellM;
  Require(std::isfinite(cells) && cells >= 0.0 && cells <= kCells && cells == std::round(cells));
  return static_cast<int>(cells);
}

void CheckResolved(const smoke::v1::Room& room, const smoke::scenario::MeshImportReport& report) {
  Require(!room.has_mesh());
  Require(report.had_mesh);
  Require(room.obstacles_size() == report.boxes);
  int64_t cells = 0;
  for (const smoke::v1::Box& box : room.obstacles()) {
    const int i0 = CellOf(box.min_m().x()), i1 = CellOf(box.max_m().x());
    const int j0 = CellOf(box.min_m().y()), j1 = CellOf(box.max_m().y());
    const int k0 = CellOf(box.min_m().z()), k1 = CellOf(box.max_m().z());
    Require(i0 < i1 && j0 < j1 && k0 < k1);
    cells += int64_t{i1 - i0} * (j1 - j0) * (k1 - k0);
  }
  Require(cells == report.solid_cells);
  smoke::v1::Scenario scenario;
  *scenario.mutable_room() = room;
  Require(smoke::scenario::ValidateScenario(scenario).ok());
  absl::StatusOr<smoke::sim::CellMap> map = smoke::sim::CellMap::Build(room);
  Require(map.ok());
  // Disjoint boxes: the map's solid cells are exactly their sum.
  Require(map->interior_cells() - map->FreeCells() == report.solid_cells);

  smoke::v1::Room again = room;
  absl::StatusOr<smoke::scenario::MeshImportReport> second =
      smoke::scenario::ResolveMesh(&again, "");
  Require(second.ok() && !second->had_mesh);
  Require(again.SerializeAsString() == room.SerializeAsString());
}

}  // namespace

// LeakSanitizer reads this at start-up: no leak whose allocation stack passes through assimp.
extern "C" const char* __lsan_default_suppressions() { return "leak:libassimp.so\n"; }

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const smoke::v1::Room before = SmallRoom(data[0], data + 1, size - 1);
  smoke::v1::Room room = before;
  absl::StatusOr<smoke::scenario::MeshImportReport> report =
      smoke::scenario::ResolveMesh(&room, "");
  if (report.ok()) {
    CheckResolved(room, *report);
    return 0;
  }
  const absl::StatusCode code = report.status().code();
  Require(code == absl::StatusCode::kInvalidArgument ||
          code == absl::StatusCode::kResourceExhausted);
  Require(absl::StartsWith(report.status().message(), "room.mesh"));
  Require(room.SerializeAsString() == before.SerializeAsString());
  return 0;
}
