#include "server/scenario/mesh_import.h"

#include <assimp/IOStream.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "server/scenario/scenario_loader.h"
#include "server/sim/cell_map.h"

namespace smoke::scenario {
namespace {

using smoke::v1::MeshGeometry;

template <typename... Parts>
absl::Status Invalid(const Parts&... parts) {
  return absl::InvalidArgumentError(absl::StrCat(parts...));
}

template <typename... Parts>
absl::Status OverLimit(const Parts&... parts) {
  return absl::ResourceExhaustedError(absl::StrCat(parts...));
}

constexpr std::array<absl::string_view, 4> kFormats = {"obj", "gltf", "glb", "fbx"};

struct Vec3d {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

// p -> linear * p + translation, row-major.
struct Affine {
  std::array<std::array<double, 3>, 3> linear{};
  Vec3d translation;

  Vec3d Apply(const Vec3d& p) const {
    const auto row = [&](int r) {
      return linear[r][0] * p.x + linear[r][1] * p.y + linear[r][2] * p.z;
    };
    return {row(0) + translation.x, row(1) + translation.y, row(2) + translation.z};
  }
  // this o other: applies `other` first.
  Affine Then(const Affine& other) const {
    Affine out;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        out.linear[r][c] = linear[r][0] * other.linear[0][c] + linear[r][1] * other.linear[1][c] +
                           linear[r][2] * other.linear[2][c];
      }
    }
    out.translation = Apply(other.translation);
    return out;
  }
};

Affine FromAssimp(const aiMatrix4x4& m) {
  const auto d = [](ai_real v) { return static_cast<double>(v); };
  Affine a;
  a.linear = {{{d(m.a1), d(m.a2), d(m.a3)}, {d(m.b1), d(m.b2), d(m.b3)},
               {d(m.c1), d(m.c2), d(m.c3)}}};
  a.translation = {d(m.a4), d(m.b4), d(m.c4)};
  return a;
}

// scale * R(up_axis) p + offset_m (scenario.proto, MeshGeometry).
Affine RoomTransform(const MeshGeometry& mesh) {
  const double s = mesh.has_scale() ? mesh.scale() : 1.0;
  Affine a;
  if (mesh.up_axis() == smoke::v1::UP_AXIS_Z) {
    a.linear = {{{s, 0.0, 0.0}, {0.0, 0.0, s}, {0.0, -s, 0.0}}};  // (x, y, z) -> (x, z, -y)
  } else {
    a.linear = {{{s, 0.0, 0.0}, {0.0, s, 0.0}, {0.0, 0.0, s}}};
  }
  a.translation = {mesh.offset_m().x(), mesh.offset_m().y(), mesh.offset_m().z()};
  return a;
}

// The room's grid, as CellMap builds it.
struct Grid {
  int nx = 0;
  int ny = 0;
  int nz = 0;
  double h = 0.0;
  Vec3d size_m;
  int64_t rows() const { return int64_t{ny} * nz; }
};

absl::StatusOr<Grid> GridOf(const smoke::v1::Room& room) {
  const double h = room.cell_size_m();
  const Vec3d size{room.size_m().x(), room.size_m().y(), room.size_m().z()};
  for (double v : {h, size.x, size.y, size.z}) {
    if (!(std::isfinite(v) && v > 0.0)) {
      return Invalid("room.mesh: needs a grid to voxelise on: room.size_m and room.cell_size_m "
                     "must be finite and > 0");
    }
  }
  using sim::CellMap;
  const double n[3] = {CellMap::CellsAlong(size.x, h), CellMap::CellsAlong(size.y, h),
                       CellMap::CellsAlong(size.z, h)};
  if (n[0] * n[1] * n[2] > static_cast<double>(CellMap::kMaxInteriorCells)) {
    return Invalid("room.mesh: the room's grid of ", n[0] * n[1] * n[2],
                   " cells exceeds the limit of ", CellMap::kMaxInteriorCells, " cells");
  }
  return Grid{static_cast<int>(n[0]), static_cast<int>(n[1]), static_cast<int>(n[2]), h, size};
}

bool IsKnownFormat(absl::string_view format) {
  return std::find(kFormats.begin(), kFormats.end(), format) != kFormats.end();
}

// The format assimp reads the bytes as: `format`, else (for a path) the file's extension.
absl::StatusOr<std::string> FormatOf(const MeshGeometry& mesh) {
  if (!mesh.format().empty()) {
    if (IsKnownFormat(mesh.format())) return mesh.format();
    return Invalid("room.mesh.format: must be obj, gltf, glb or fbx, got \"", mesh.format(), "\"");
  }
  if (mesh.has_data()) {
    return Invalid("room.mesh.format: required with room.mesh.data (obj, gltf, glb or fbx)");
  }
  const absl::string_view path = mesh.path();
  const size_t slash = path.rfind('/');
  const size_t dot = path.rfind('.');
  const bool has_extension = dot != absl::string_view::npos &&
                             (slash == absl::string_view::npos || dot > slash);
  const std::string extension =
      has_extension ? absl::AsciiStrToLower(path.substr(dot + 1)) : std::string();
  if (IsKnownFormat(extension)) return extension;
  return Invalid("room.mesh.path: the extension \"", extension,
                 "\" is not obj, gltf, glb or fbx (set room.mesh.format)");
}

// The settings of the mesh, before anything is read.
absl::Status CheckMeshSettings(const MeshGeometry& mesh, const std::string& base_dir) {
  if (mesh.source_case() == MeshGeometry::SOURCE_NOT_SET) {
    return Invalid("room.mesh: set path or data");
  }
  if (mesh.has_path() && base_dir.empty()) {
    return Invalid("room.mesh.path: there is no folder to read it from (a server reads no "
                   "files); send the mesh's bytes in room.mesh.data");
  }
  if (mesh.has_path() && mesh.path().empty()) return Invalid("room.mesh.path: must not be empty");
  if (mesh.has_scale() && !(std::isfinite(mesh.scale()) && mesh.scale() > 0.0)) {
    return Invalid("room.mesh.scale: must be finite and > 0, got ", mesh.scale());
  }
  for (const auto& [axis, value] : {std::pair{"x", mesh.offset_m().x()},
                                    std::pair{"y", mesh.offset_m().y()},
                                    std::pair{"z", mesh.offset_m().z()}}) {
    if (!std::isfinite(value)) {
      return Invalid("room.mesh.offset_m.", axis, ": must be finite, got ", value);
    }
  }
  if (!smoke::v1::UpAxis_IsValid(mesh.up_axis())) {
    return Invalid("room.mesh.up_axis: unknown UpAxis ", mesh.up_axis());
  }
  return absl::OkStatus();
}

// The mesh file's bytes: room.mesh.data, or the file (kept in `*owned`).
absl::StatusOr<absl::string_view> MeshBytes(const MeshGeometry& mesh, const std::string& base_dir,
                                            std::string* owned) {
  if (mesh.has_data()) {
    if (static_cast<int64_t>(mesh.data().size()) > kMaxMeshFileBytes) {
      return OverLimit("room.mesh.data: ", mesh.data().size(), " bytes exceeds the limit of ",
                       kMaxMeshFileBytes, " bytes");
    }
    return absl::string_view(mesh.data());
  }
  const std::string path =
      mesh.path().front() == '/' ? mesh.path() : absl::StrCat(base_dir, "/", mesh.path());
  absl::StatusOr<std::string> contents = ReadRegularFile(path, kMaxMeshFileBytes);
  if (!contents.ok()) {
    return absl::Status(contents.status().code(),
                        absl::StrCat("room.mesh.path: ", contents.status().message()));
  }
  *owned = *std::move(contents);
  return absl::string_view(*owned);
}

// assimp's file access while it parses bytes from memory: every other file (an OBJ's mtllib, a
// glTF's external buffer or texture) is refused, so that a mesh sent over RPC cannot make the
// server read its disk.
class NoFileSystem final : public Assimp::IOSystem {
 public:
  bool Exists(const char* /*file*/) const override { return false; }
  char getOsSeparator() const override { return '/'; }
  Assimp::IOStream* Open(const char* /*file*/, const char* /*mode*/) override { return nullptr; }
  void Close(Assimp::IOStream* stream) override { delete stream; }
};

// Parses the bytes; the scene is owned by `*importer`. Only positions are kept, so that
// JoinIdenticalVertices welds every vertex at one position (flat normals and UV seams split
// them) and the closedness test can compare indices.
absl::StatusOr<const aiScene*> ImportScene(absl::string_view bytes, const std::string& format,
                                           absl::string_view field, Assimp::Importer* importer) {
  importer->SetIOHandler(new NoFileSystem());  // the importer owns and deletes it
  importer->SetPropertyInteger(
      AI_CONFIG_PP_RVC_FLAGS,
      aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS | aiComponent_COLORS |
          aiComponent_TEXCOORDS | aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
          aiComponent_TEXTURES | aiComponent_LIGHTS | aiComponent_CAMERAS |
          aiComponent_MATERIALS);
  const unsigned flags =
      aiProcess_RemoveComponent | aiProcess_Triangulate | aiProcess_JoinIdenticalVertices;
  const aiScene* scene = importer->ReadFileFromMemory(bytes.data(), bytes.size(), flags,
                                                      format.c_str());
  if (scene == nullptr) {
    return Invalid(field, ": assimp cannot read it as ", format, ": ",
                   importer->GetErrorString());
  }
  return scene;
}

using Triangle = std::array<uint32_t, 3>;

// One mesh of the file: its vertices (mesh frame) and triangles, read once however many nodes
// place it.
struct SourceMesh {
  std::string name;
  std::vector<Vec3d> vertices;
  std::vector<Triangle> triangles;  // without those that repeat a vertex (no area)
  bool closed = false;
};

// Every edge shared by exactly two triangles (in either direction).
bool IsClosed(const std::vector<Triangle>& triangles) {
  if (triangles.empty()) return false;
  std::vector<uint64_t> edges;
  edges.reserve(3 * triangles.size());
  for (const Triangle& t : triangles) {
    for (int e = 0; e < 3; ++e) {
      const uint64_t a = t[static_cast<size_t>(e)];
      const uint64_t b = t[static_cast<size_t>((e + 1) % 3)];
      edges.push_back(std::min(a, b) << 32 | std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size(); i += 2) {
    if (i + 1 >= edges.size() || edges[i] != edges[i + 1]) return false;
    if (i + 2 < edges.size() && edges[i + 2] == edges[i]) return false;
  }
  return true;
}

absl::StatusOr<SourceMesh> ReadMesh(const aiMesh& mesh, unsigned index) {
  SourceMesh out;
  out.name =
      mesh.mName.length > 0 ? std::string(mesh.mName.C_Str()) : absl::StrCat("mesh ", index);
  if (mesh.mNumVertices > 0 && mesh.mVertices == nullptr) {
    return Invalid("room.mesh: mesh \"", out.name, "\" has no vertex positions");
  }
  out.vertices.reserve(mesh.mNumVertices);
  for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
    const aiVector3D& p = mesh.mVertices[v];
    const Vec3d q{static_cast<double>(p.x), static_cast<double>(p.y), static_cast<double>(p.z)};
    if (!(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z))) {
      return Invalid("room.mesh: mesh \"", out.name, "\" vertex ", v, " (", q.x, ", ", q.y, ", ",
                     q.z, "): every coordinate must be finite");
    }
    out.vertices.push_back(q);
  }
  for (unsigned f = 0; f < mesh.mNumFaces && mesh.mFaces != nullptr; ++f) {
    const aiFace& face = mesh.mFaces[f];
    if (face.mNumIndices != 3 || face.mIndices == nullptr) continue;  // points and lines
    const Triangle t = {face.mIndices[0], face.mIndices[1], face.mIndices[2]};
    if (std::any_of(t.begin(), t.end(), [&](uint32_t i) { return i >= mesh.mNumVertices; })) {
      return Invalid("room.mesh: mesh \"", out.name, "\" face ", f,
                     " has a vertex index out of range");
    }
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) continue;
    out.triangles.push_back(t);
  }
  out.closed = IsClosed(out.triangles);
  return out;
}

absl::StatusOr<std::vector<SourceMesh>> ReadMeshes(const aiScene& scene) {
  std::vector<SourceMesh> meshes;
  int64_t vertices = 0;
  for (unsigned m = 0; m < scene.mNumMeshes && scene.mMeshes != nullptr; ++m) {
    if (scene.mMeshes[m] == nullptr) return Invalid("room.mesh: mesh ", m, " is missing");
    vertices += scene.mMeshes[m]->mNumVertices;
    if (vertices > kMaxMeshVertices) {
      return OverLimit("room.mesh: more than ", kMaxMeshVertices, " vertices (kMaxMeshVertices)");
    }
    absl::StatusOr<SourceMesh> mesh = ReadMesh(*scene.mMeshes[m], m);
    if (!mesh.ok()) return mesh.status();
    meshes.push_back(*std::move(mesh));
  }
  return meshes;
}

// A mesh placed in the room by one scene node: mesh frame -> room frame.
struct Placement {
  size_t mesh = 0;
  Affine to_room;
};

// Walks the node tree (without recursion: a file may nest nodes deeply), composing the node
// transforms. Counts the triangles placed and names the open meshes placed in `*report`.
absl::StatusOr<std::vector<Placement>> PlaceMeshes(const aiScene& scene,
                                                   const std::vector<SourceMesh>& meshes,
                                                   const Affine& room, MeshImportReport* report) {
  std::vector<Placement> placements;
  std::vector<bool> named(meshes.size(), false);
  std::vector<std::pair<const aiNode*, Affine>> stack;
  if (scene.mRootNode != nullptr) stack.emplace_back(scene.mRootNode, room);
  while (!stack.empty()) {
    const auto [node, parent] = stack.back();
    stack.pop_back();
    const Affine to_room = parent.Then(FromAssimp(node->mTransformation));
    for (unsigned i = 0; i < node->mNumMeshes && node->mMeshes != nullptr; ++i) {
      const unsigned m = node->mMeshes[i];
      if (m >= meshes.size()) {
        return Invalid("room.mesh: a node names mesh ", m, ", which is missing");
      }
      report->triangles += static_cast<int64_t>(meshes[m].triangles.size());
      if (report->triangles > kMaxMeshTriangles) {
        return OverLimit("room.mesh: more than ", kMaxMeshTriangles,
                         " triangles placed (kMaxMeshTriangles)");
      }
      if (meshes[m].closed) {
        placements.push_back({m, to_room});
      } else if (!named[m] && !meshes[m].triangles.empty()) {
        named[m] = true;
        report->open_meshes.push_back(meshes[m].name);
      }
    }
    for (unsigned c = node->mNumChildren; c > 0 && node->mChildren != nullptr; --c) {
      if (node->mChildren[c - 1] != nullptr) stack.emplace_back(node->mChildren[c - 1], to_room);
    }
  }
  if (report->triangles == 0) return Invalid("room.mesh: the file holds no triangles");
  return placements;
}

// The mesh's vertices in the room frame; each finite and within kMaxMeshCoordinateM.
absl::StatusOr<std::vector<Vec3d>> RoomVertices(const SourceMesh& mesh, const Affine& to_room) {
  std::vector<Vec3d> out;
  out.reserve(mesh.vertices.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3d p = to_room.Apply(mesh.vertices[v]);
    for (double c : {p.x, p.y, p.z}) {
      if (std::isfinite(c) && std::abs(c) <= kMaxMeshCoordinateM) continue;
      return Invalid("room.mesh: mesh \"", mesh.name, "\" vertex ", v, " maps to (", p.x, ", ",
                     p.y, ", ", p.z, ") m in the room frame; every coordinate must be finite "
                     "and within +-", kMaxMeshCoordinateM, " m (check the file, scale, offset_m)");
    }
    out.push_back(p);
  }
  return out;
}

// The first cell in [0, n] whose centre (i + 0.5) h is >= x (`strict`: > x); n when none.
int FirstCentre(double x, double h, int n, bool strict) {
  const auto passes = [&](int i) {
    const double centre = (i + 0.5) * h;
    return strict ? centre > x : centre >= x;
  };
  const double estimate = std::ceil(x / h - 0.5);
  int i = estimate <= 0.0 ? 0 : (estimate >= n ? n : static_cast<int>(estimate));
  while (i > 0 && passes(i - 1)) --i;
  while (i < n && !passes(i)) ++i;
  return i;
}

// The sign of a d - b c, exact (Kahan's difference of products, when the plain one is too close
// to zero to trust): the inside test must agree with itself on every shared edge and vertex.
int SignOfDifference(double a, double d, double b, double c) {
  const double ad = a * d;
  const double bc = b * c;
  const double plain = ad - bc;
  const double bound = 2.0 * DBL_EPSILON * (std::abs(ad) + std::abs(bc));
  if (plain > bound) return 1;
  if (plain < -bound) return -1;
  const double w = b * c;
  const double exact = std::fma(a, d, -w) + std::fma(-b, c, w);
  return (exact > 0.0) - (exact < 0.0);
}

// Which side of the edge p -> q (translated so that the ray is the origin) the ray passes, with
// the ray nudged by (e, e^2) in (y, z) when it passes exactly through the edge's line.
int EdgeSide(double py, double pz, double qy, double qz) {
  const int side = SignOfDifference(py, qz, pz, qy);
  if (side != 0) return side;
  if (qz != pz) return qz > pz ? -1 : 1;
  if (qy != py) return qy > py ? 1 : -1;
  return 0;
}

// Collects the +x ray crossings of one solid per row of cell centres, then adds the cells
// inside it (odd crossings beyond the centre) to a per-row difference array, so that any
// number of overlapping solids costs one pass over the grid at the end.
class Voxeliser {
 public:
  explicit Voxeliser(const Grid& grid)
      : grid_(grid), starts_(static_cast<size_t>((grid.nx + 1) * grid.rows()), 0) {}

  absl::Status AddSolid(const std::vector<Vec3d>& vertices,
                        const std::vector<Triangle>& triangles) {
    crossings_.clear();
    for (const Triangle& t : triangles) {
      if (absl::Status st = Trace(vertices[t[0]], vertices[t[1]], vertices[t[2]]); !st.ok()) {
        return st;
      }
    }
    std::sort(crossings_.begin(), crossings_.end());
    for (size_t first = 0; first < crossings_.size();) {
      size_t last = first;
      while (last < crossings_.size() && crossings_[last].first == crossings_[first].first) ++last;
      AddRow(crossings_[first].first, first, last);
      first = last;
    }
    return absl::OkStatus();
  }

  // Calls emit(j, k, runs) for every row (k outer, j inner), runs being [i0, i1) solid cells.
  template <typename Emit>
  void ForEachRow(Emit emit) const {
    std::vector<std::pair<int, int>> runs;
    const size_t stride = static_cast<size_t>(grid_.nx) + 1;
    for (int64_t row = 0; row < grid_.rows(); ++row) {
      runs.clear();
      int depth = 0;
      const int* d = &starts_[static_cast<size_t>(row) * stride];
      for (int i = 0; i < grid_.nx; ++i) {
        const bool was = depth > 0;
        depth += d[i];
        if (depth > 0 && !was) runs.emplace_back(i, grid_.nx);
        if (depth <= 0 && was) runs.back().second = i;
      }
      emit(static_cast<int>(row % grid_.ny), static_cast<int>(row / grid_.ny), runs);
    }
  }

 private:
  absl::Status Trace(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    const double h = grid_.h;
    const int j0 = FirstCentre(std::min({a.y, b.y, c.y}), h, grid_.ny, false);
    const int j1 = FirstCentre(std::max({a.y, b.y, c.y}), h, grid_.ny, true);
    const int k0 = FirstCentre(std::min({a.z, b.z, c.z}), h, grid_.nz, false);
    const int k1 = FirstCentre(std::max({a.z, b.z, c.z}), h, grid_.nz, true);
    row_tests_ += int64_t{std::max(0, j1 - j0)} * std::max(0, k1 - k0);
    if (row_tests_ > kMaxMeshRowTests) {
      return OverLimit("room.mesh: the solids cover more than ", kMaxMeshRowTests,
                       " (triangle, row of cells) pairs on this grid (kMaxMeshRowTests); use "
                       "fewer or smaller triangles, or a coarser cell_size_m");
    }
    for (int k = k0; k < k1; ++k) {
      for (int j = j0; j < j1; ++j) {
        const double y = (j + 0.5) * h;
        const double z = (k + 0.5) * h;
        double x = 0.0;
        if (Crosses(a, b, c, y, z, &x)) crossings_.emplace_back(j + int64_t{grid_.ny} * k, x);
      }
    }
    return absl::OkStatus();
  }

  // Whether the +x line through (y, z) crosses the triangle, and where (*x).
  static bool Crosses(const Vec3d& a, const Vec3d& b, const Vec3d& c, double y, double z,
                      double* x) {
    const double ay = a.y - y, az = a.z - z, by = b.y - y, bz = b.z - z;
    const double cy = c.y - y, cz = c.z - z;
    const int side = EdgeSide(ay, az, by, bz);
    if (side == 0 || EdgeSide(by, bz, cy, cz) != side || EdgeSide(cy, cz, ay, az) != side) {
      return false;
    }
    // Barycentric weights of the crossing: the signed areas opposite each vertex.
    const double wa = by * cz - bz * cy, wb = cy * az - cz * ay, wc = ay * bz - az * by;
    const double sum = wa + wb + wc;
    const double mean = (a.x + b.x + c.x) / 3.0;
    const double at = sum != 0.0 ? (wa * a.x + wb * b.x + wc * c.x) / sum : mean;
    *x = std::clamp(std::isfinite(at) ? at : mean, std::min({a.x, b.x, c.x}),
                    std::max({a.x, b.x, c.x}));
    return true;
  }

  // The cells of one row inside the solid: a centre is inside when an odd number of the row's
  // crossings [first, last) lie beyond it (x > centre).
  void AddRow(int64_t row, size_t first, size_t last) {
    int* d = &starts_[static_cast<size_t>(row) * (static_cast<size_t>(grid_.nx) + 1)];
    const size_t n = last - first;
    for (size_t t = 0; t <= n; ++t) {
      if ((n - t) % 2 == 0) continue;  // centres in [x_{t-1}, x_t) have n - t crossings beyond
      const auto first_at = [&](size_t c) {
        return FirstCentre(crossings_[first + c].second, grid_.h, grid_.nx, false);
      };
      const int i0 = t == 0 ? 0 : first_at(t - 1);
      const int i1 = t == n ? grid_.nx : first_at(t);
      if (i0 >= i1) continue;
      ++d[i0];
      --d[i1];
    }
  }

  Grid grid_;
  std::vector<int> starts_;  // per row, nx + 1 entries: +1 where a solid's run starts, -1 after
  std::vector<std::pair<int64_t, double>> crossings_;  // (row, x) of the solid being added
  int64_t row_tests_ = 0;
};

absl::Status TooManyBoxes() {
  return OverLimit("room.mesh: the solid cells need more than ", kMaxMeshBoxes,
                   " boxes (kMaxMeshBoxes); use a coarser cell_size_m or simpler solids");
}

// A box of cells [i0, i1) x [j0, j1) x [k0, k1).
struct CellBox {
  int i0, i1, j0, j1, k0, k1;
};

// Merges the rows' runs into boxes: runs with the same x extent in consecutive rows of a slice
// become rectangles, rectangles with the same extent in consecutive slices become boxes.
class BoxMerger {
 public:
  explicit BoxMerger(const Grid& grid) : grid_(grid) {}

  absl::Status AddRow(int j, int k, const std::vector<std::pair<int, int>>& runs) {
    if (j == 0 && k > 0) CloseSlice(k - 1);
    std::map<std::pair<int, int>, int> still_open;  // (i0, i1) -> j0
    for (const auto& run : runs) {
      solid_cells_ += run.second - run.first;
      const auto it = open_rects_.find(run);
      still_open[run] = it != open_rects_.end() ? it->second : j;
      if (it != open_rects_.end()) open_rects_.erase(it);
    }
    for (const auto& [extent, j0] : open_rects_) {
      slice_.push_back({extent.first, extent.second, j0, j});
    }
    open_rects_ = std::move(still_open);
    if (static_cast<int64_t>(boxes_.size()) > kMaxMeshBoxes) return TooManyBoxes();
    return absl::OkStatus();
  }

  std::vector<CellBox> Finish() {
    CloseSlice(grid_.nz - 1);
    for (const auto& [r, k0] : open_boxes_) {
      boxes_.push_back({r[0], r[1], r[2], r[3], k0, grid_.nz});
    }
    open_boxes_.clear();
    return std::move(boxes_);
  }
  int64_t solid_cells() const { return solid_cells_; }

 private:
  // Ends slice k: its last rectangles close, then the slice's rectangles extend the open boxes.
  void CloseSlice(int k) {
    for (const auto& [extent, j0] : open_rects_) {
      slice_.push_back({extent.first, extent.second, j0, grid_.ny});
    }
    open_rects_.clear();
    std::map<std::array<int, 4>, int> still_open;  // (i0, i1, j0, j1) -> k0
    for (const std::array<int, 4>& r : slice_) {
      const auto it = open_boxes_.find(r);
      still_open[r] = it != open_boxes_.end() ? it->second : k;
      if (it != open_boxes_.end()) open_boxes_.erase(it);
    }
    for (const auto& [r, k0] : open_boxes_) boxes_.push_back({r[0], r[1], r[2], r[3], k0, k});
    open_boxes_ = std::move(still_open);
    slice_.clear();
  }

  Grid grid_;
  std::map<std::pair<int, int>, int> open_rects_;
  std::vector<std::array<int, 4>> slice_;  // the closed rectangles of the current slice
  std::map<std::array<int, 4>, int> open_boxes_;
  std::vector<CellBox> boxes_;
  int64_t solid_cells_ = 0;
};

// Voxelises the placed solids and merges their cells into boxes.
absl::StatusOr<std::vector<CellBox>> SolidBoxes(const std::vector<SourceMesh>& meshes,
                                                const std::vector<Placement>& placements,
                                                const Grid& grid, MeshImportReport* report) {
  if (placements.empty()) return std::vector<CellBox>();
  Voxeliser voxeliser(grid);
  for (const Placement& placement : placements) {
    const SourceMesh& mesh = meshes[placement.mesh];
    absl::StatusOr<std::vector<Vec3d>> vertices = RoomVertices(mesh, placement.to_room);
    if (!vertices.ok()) return vertices.status();
    if (absl::Status st = voxeliser.AddSolid(*vertices, mesh.triangles); !st.ok()) return st;
    ++report->solids;
  }
  BoxMerger merger(grid);
  absl::Status merged = absl::OkStatus();
  voxeliser.ForEachRow([&](int j, int k, const std::vector<std::pair<int, int>>& runs) {
    if (merged.ok()) merged = merger.AddRow(j, k, runs);
  });
  if (!merged.ok()) return merged;
  std::vector<CellBox> boxes = merger.Finish();
  if (static_cast<int64_t>(boxes.size()) > kMaxMeshBoxes) return TooManyBoxes();
  report->solid_cells = merger.solid_cells();
  return boxes;
}

// Box faces on cell boundaries, the far ones clamped into the room (the grid may end up to a
// thousandth of a cell past size_m): each box holds exactly its cells' centres.
void AppendBoxes(const std::vector<CellBox>& boxes, const Grid& grid, smoke::v1::Room* room) {
  const double h = grid.h;
  for (const CellBox& b : boxes) {
    smoke::v1::Box* box = room->add_obstacles();
    box->mutable_min_m()->set_x(b.i0 * h);
    box->mutable_min_m()->set_y(b.j0 * h);
    box->mutable_min_m()->set_z(b.k0 * h);
    box->mutable_max_m()->set_x(std::min(b.i1 * h, grid.size_m.x));
    box->mutable_max_m()->set_y(std::min(b.j1 * h, grid.size_m.y));
    box->mutable_max_m()->set_z(std::min(b.k1 * h, grid.size_m.z));
  }
}

}  // namespace

absl::StatusOr<MeshImportReport> ResolveMesh(smoke::v1::Room* room, const std::string& base_dir) {
  MeshImportReport report;
  if (!room->has_mesh()) return report;
  report.had_mesh = true;
  const MeshGeometry& mesh = room->mesh();
  if (absl::Status st = CheckMeshSettings(mesh, base_dir); !st.ok()) return st;
  absl::StatusOr<std::string> format = FormatOf(mesh);
  if (!format.ok()) return format.status();
  absl::StatusOr<Grid> grid = GridOf(*room);
  if (!grid.ok()) return grid.status();

  std::string file;
  absl::StatusOr<absl::string_view> bytes = MeshBytes(mesh, base_dir, &file);
  if (!bytes.ok()) return bytes.status();
  Assimp::Importer importer;
  const absl::string_view source = mesh.has_data() ? "room.mesh.data" : "room.mesh.path";
  absl::StatusOr<const aiScene*> scene = ImportScene(*bytes, *format, source, &importer);
  if (!scene.ok()) return scene.status();
  absl::StatusOr<std::vector<SourceMesh>> meshes = ReadMeshes(**scene);
  if (!meshes.ok()) return meshes.status();
  absl::StatusOr<std::vector<Placement>> placements =
      PlaceMeshes(**scene, *meshes, RoomTransform(mesh), &report);
  if (!placements.ok()) return placements.status();
  absl::StatusOr<std::vector<CellBox>> boxes = SolidBoxes(*meshes, *placements, *grid, &report);
  if (!boxes.ok()) return boxes.status();

  AppendBoxes(*boxes, *grid, room);
  report.boxes = static_cast<int64_t>(boxes->size());
  room->clear_mesh();
  return report;
}

}  // namespace smoke::scenario
