// BuildingMask: what is solid in a room, cell by cell, as the client draws it: the rule that turns
// a room's geometry (service.proto RoomGeometry, from GetRoom or a recording's header) into air,
// walls, obstacles, floor, ceiling and closed openings, on the room's own grid.
//
//   absl::StatusOr<BuildingMask> mask = BuildingMask::FromRoomInfo(room_info);
//   if (mask->At(i, j, k) == CellKind::kWall) ...
//
// The rule (the server's cell map, server/sim/cell_map.h, seen from outside): on the grid of
// RoomInfo's nx x ny x nz cells of cell_size_m, a cell is air when its centre lies in a space's
// box, and wall otherwise; a solid's box makes the cells whose centre it holds obstacles; an
// internal opening's cells (centre in its box and in no space) are air while it is open and a
// closed pane (door, window or vent by its kind) while it is shut. Around the grid lies a hull
// one layer thick: the floor under it, the ceiling over it, walls on its four sides, where an
// opening to the outside covers hull cells that are open (kOutside) or closed panes. A RoomInfo
// without geometry (an older server) or without spaces is one space over the whole grid. Opening
// states come from RoomInfo.status.openings; an opening it does not list is drawn closed.
//
// Cells are addressed by padded coordinates: interior cells i in [0, nx) and so on, the hull at
// -1 and nx. Cell i spans [Edge(0, i), Edge(0, i + 1)) on x: i h inside; the hull layer is
// min(h, 0.25 m) thick.
//
// Errors (FromRoomInfo): InvalidArgument, naming the field, for a grid with an axis outside
// [1, 4096] cells or more than kMaxCells cells, a cell size that is not finite and positive, and
// a box with a non-finite coordinate. A plain value (copyable, comparable); thread-compatible.
#ifndef SMOKE_CLIENT_RENDER_BUILDING_MASK_H_
#define SMOKE_CLIENT_RENDER_BUILDING_MASK_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "smoke/v1/service.pb.h"

namespace smoke::render {

enum class CellKind : uint8_t {
  kAir = 0,   // a space's free air, or an open internal opening
  kOutside,   // an open opening to the outside (a hull cell)
  kWall,      // a cell of no space, or the hull's side walls
  kObstacle,  // a solid's cell
  kFloor,     // the hull layer under the grid
  kCeiling,   // the hull layer over the grid
  kDoor,      // a closed opening's cells, by the opening's kind
  kWindow,
  kVent,
};

// Whether light and sight stop at a cell of this kind.
constexpr bool IsSolid(CellKind kind) {
  return kind != CellKind::kAir && kind != CellKind::kOutside;
}

struct BuildingOpening {
  std::string name;
  smoke::v1::OpeningKind kind = smoke::v1::OPENING_KIND_UNSPECIFIED;
  bool internal = false;
  bool open = false;
  std::array<float, 3> min_m{};  // the cells it covers, cell faces, clipped to the hull
  std::array<float, 3> max_m{};
  friend bool operator==(const BuildingOpening&, const BuildingOpening&) = default;
};

class BuildingMask {
 public:
  static constexpr int kMaxAxisCells = 4096;
  static constexpr int64_t kMaxCells = int64_t{1} << 24;  // interior cells
  static constexpr float kMaxHullM = 0.25f;               // the hull layer's most thickness

  static absl::StatusOr<BuildingMask> FromRoomInfo(const smoke::v1::RoomInfo& info);
  // The room box alone, for a scene without a building: one cell per axis of the room's size,
  // all air, inside a hull of kMaxHullM (or the room's size, where smaller).
  static BuildingMask WholeRoom(const std::array<float, 3>& room_size_m);

  // Interior cells per axis.
  const std::array<int, 3>& cells() const { return cells_; }
  // The kind of padded cell (i, j, k), each in [-1, n]; kOutside beyond.
  CellKind At(int i, int j, int k) const;
  // The lower face of padded index e on `axis` (e in [-1, n + 1]), metres.
  float Edge(int axis, int e) const;
  const std::vector<BuildingOpening>& openings() const { return openings_; }

  friend bool operator==(const BuildingMask&, const BuildingMask&) = default;

 private:
  BuildingMask(std::array<int, 3> cells, std::array<float, 3> cell_m);
  size_t IndexOf(int i, int j, int k) const;
  CellKind& Cell(int i, int j, int k) { return kinds_[IndexOf(i, j, k)]; }
  // The padded indices along `axis` whose cell centre lies in [lo, hi] (the server's rule),
  // as [first, end); `interior` limits them to [0, n).
  std::array<int, 2> CentresIn(int axis, double lo, double hi, bool interior) const;
  void MarkHull();
  void MarkSpaces(const smoke::v1::RoomGeometry& geometry, std::vector<uint8_t>* in_space);
  void MarkSolids(const smoke::v1::RoomGeometry& geometry);
  void MarkOpenings(const smoke::v1::RoomInfo& info, const std::vector<uint8_t>& in_space);

  std::array<int, 3> cells_{};
  std::array<float, 3> cell_m_{};
  std::array<float, 3> hull_m_{};
  std::vector<CellKind> kinds_;  // (nx + 2) (ny + 2) (nz + 2), x fastest
  std::vector<BuildingOpening> openings_;
};

}  // namespace smoke::render

#endif  // SMOKE_CLIENT_RENDER_BUILDING_MASK_H_
