// Mesh import: turns a game level's geometry (Room.mesh: an OBJ, glTF or FBX file read by
// assimp) into obstacle boxes on the room's grid, before the scenario is validated.
//
//   absl::StatusOr<MeshImportReport> report = ResolveMesh(scenario.mutable_room(), "scenarios");
//   if (!report.ok()) return report.status();  // "room.mesh.path: level.obj: cannot open: ..."
//   // scenario.room() now has no mesh and report->boxes more obstacles.
//
// The rule. A mesh of the file (an OBJ object or group, a glTF primitive, an FBX mesh) is a
// closed solid when every edge of its triangles is shared by exactly two of them (vertices at
// the same position are one vertex). Every cell of the room's grid (CellMap's: CellsAlong
// cells per axis) whose centre lies inside a closed solid becomes solid; "inside" is the parity
// of the solid's surface crossings along +x from the centre, with a symbolic tie-break (the
// centre is nudged by an infinitesimal (e, e^2) in (y, z)) so that a ray through an edge or a
// vertex crosses exactly one of the triangles there. Within one mesh nested shells are
// cavities; separate meshes are united. Meshes that are not closed are skipped and named in the
// report. Each mesh is placed once per scene node that uses it, with the node transforms, then
// mapped to the room frame as scale * R(up_axis) p + offset_m (scenario.proto, MeshGeometry).
// The solid cells become boxes on cell boundaries (runs along x, merged along y, then z), so
// that each box covers exactly its cells by CellMap's obstacle rule.
//
// Cost: the triangles are bucketed by the rows of cell centres their (y, z) extent covers, so
// the work is the triangles' covered rows plus one pass over the grid, not triangles x rows.
//
// Thread-safety: stateless; safe to call concurrently on different rooms.
#ifndef SMOKE_SERVER_SCENARIO_MESH_IMPORT_H_
#define SMOKE_SERVER_SCENARIO_MESH_IMPORT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::scenario {

// Largest mesh file (or `data`) read: a detailed level is tens of MiB; assimp needs several
// times the file's size in memory, so the cap keeps one scenario from exhausting a server.
inline constexpr int64_t kMaxMeshFileBytes = int64_t{256} << 20;  // 256 MiB
// Most triangles placed in the room (every node instance counts): a game level has well under
// a million; each costs a few hundred bytes while voxelising.
inline constexpr int64_t kMaxMeshTriangles = 5'000'000;
// Most vertices in the file's meshes, for the same reason (after welding equal positions).
inline constexpr int64_t kMaxMeshVertices = 10'000'000;
// Most (triangle, row of cell centres) pairs tested: a few triangles as large as the room at a
// fine grid would otherwise make a small file cost minutes. Levels need a few million.
inline constexpr int64_t kMaxMeshRowTests = 64'000'000;
// Most obstacle boxes written: each is a Box in the scenario (about 100 bytes, stored and sent
// with the room) and a loop in CellMap::Build. A level gives hundreds to thousands.
inline constexpr int64_t kMaxMeshBoxes = 1'000'000;
// Largest |coordinate| in the room frame, metres: beyond it the inside test's products lose
// the precision a cell needs (a level is at most kilometres across).
inline constexpr double kMaxMeshCoordinateM = 1e6;

// What ResolveMesh did.
struct MeshImportReport {
  bool had_mesh = false;                 // the room had a mesh (false: nothing was done)
  int64_t triangles = 0;                 // triangles placed (node instances count each)
  int64_t solids = 0;                    // closed meshes voxelised (node instances count each)
  std::vector<std::string> open_meshes;  // names of the meshes skipped as not closed
  int64_t solid_cells = 0;               // cells whose centre lies inside a solid
  int64_t boxes = 0;                     // obstacle boxes appended to room.obstacles
};

// When room->has_mesh(): reads the mesh (room.mesh.path relative to `base_dir`, or the bytes
// of room.mesh.data), voxelises its closed solids on the room's grid, appends the solid cells
// to room->obstacles as boxes and clears room->mesh, so that a second call does nothing. An
// empty `base_dir` means that no file may be read (the server's case): a `path` is then
// InvalidArgument. On error `*room` is unchanged. Errors (messages start with the field path):
//   InvalidArgument     the mesh or its settings are wrong: no source, a format that is not
//                       obj / gltf / glb / fbx (or `data` without one), a scale that is not
//                       finite and > 0, an offset that is not finite, a room without a usable
//                       grid, a file assimp cannot parse (its message included), no triangle,
//                       a vertex that is not finite or beyond kMaxMeshCoordinateM;
//   NotFound, PermissionDenied, FailedPrecondition
//                       the file is missing, may not be read, is not a regular file;
//   ResourceExhausted   a cap above is exceeded (file size, triangles, vertices, row tests,
//                       boxes).
absl::StatusOr<MeshImportReport> ResolveMesh(smoke::v1::Room* room, const std::string& base_dir);

}  // namespace smoke::scenario

#endif  // SMOKE_SERVER_SCENARIO_MESH_IMPORT_H_
