#include "client/render/building_mask.h"

#include <algorithm>
#include <cmath>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"

namespace smoke::render {
namespace {

bool FiniteBox(const smoke::v1::Box& box) {
  for (const smoke::v1::Vec3& p : {box.min_m(), box.max_m()}) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) return false;
  }
  return true;
}

absl::Status CheckGrid(const smoke::v1::RoomInfo& info) {
  const uint32_t n[3] = {info.nx(), info.ny(), info.nz()};
  const char* names[3] = {"nx", "ny", "nz"};
  int64_t cells = 1;
  for (int a = 0; a < 3; ++a) {
    if (n[a] < 1 || n[a] > static_cast<uint32_t>(BuildingMask::kMaxAxisCells)) {
      return absl::InvalidArgumentError(absl::StrCat("room_info.", names[a], ": ", n[a],
                                                     " cells, want [1, ",
                                                     BuildingMask::kMaxAxisCells, "]"));
    }
    cells *= n[a];
  }
  if (cells > BuildingMask::kMaxCells) {
    return absl::InvalidArgumentError(absl::StrCat(
        "room_info: a grid of ", cells, " cells exceeds the renderer's ", BuildingMask::kMaxCells));
  }
  const double h = info.cell_size_m();
  if (!std::isfinite(h) || !(h > 0.0) || !std::isfinite(static_cast<float>(h))) {
    return absl::InvalidArgumentError(
        absl::StrCat("room_info.cell_size_m: ", h, " must be finite and positive"));
  }
  return absl::OkStatus();
}

absl::Status CheckBoxes(const smoke::v1::RoomGeometry& g) {
  for (int s = 0; s < g.spaces_size(); ++s) {
    if (!FiniteBox(g.spaces(s).box_m())) {
      return absl::InvalidArgumentError(
          absl::StrCat("room_info.geometry.spaces[", s, "].box_m: a coordinate is not finite"));
    }
  }
  for (int s = 0; s < g.solids_size(); ++s) {
    if (!FiniteBox(g.solids(s))) {
      return absl::InvalidArgumentError(
          absl::StrCat("room_info.geometry.solids[", s, "]: a coordinate is not finite"));
    }
  }
  for (int o = 0; o < g.openings_size(); ++o) {
    if (!FiniteBox(g.openings(o).box_m())) {
      return absl::InvalidArgumentError(
          absl::StrCat("room_info.geometry.openings[", o, "].box_m: a coordinate is not finite"));
    }
  }
  return absl::OkStatus();
}

CellKind ClosedKind(smoke::v1::OpeningKind kind) {
  switch (kind) {
    case smoke::v1::OPENING_KIND_WINDOW:
      return CellKind::kWindow;
    case smoke::v1::OPENING_KIND_VENT:
      return CellKind::kVent;
    default:
      return CellKind::kDoor;
  }
}

std::array<double, 3> Lower(const smoke::v1::Box& b) {
  return {b.min_m().x(), b.min_m().y(), b.min_m().z()};
}
std::array<double, 3> Upper(const smoke::v1::Box& b) {
  return {b.max_m().x(), b.max_m().y(), b.max_m().z()};
}

}  // namespace

BuildingMask::BuildingMask(std::array<int, 3> cells, std::array<float, 3> cell_m)
    : cells_(cells), cell_m_(cell_m) {
  for (size_t a = 0; a < 3; ++a) hull_m_[a] = std::min(cell_m[a], kMaxHullM);
  kinds_.assign(static_cast<size_t>(cells[0] + 2) * static_cast<size_t>(cells[1] + 2) *
                    static_cast<size_t>(cells[2] + 2),
                CellKind::kWall);
}

size_t BuildingMask::IndexOf(int i, int j, int k) const {
  const auto px = static_cast<size_t>(cells_[0] + 2);
  const auto py = static_cast<size_t>(cells_[1] + 2);
  return static_cast<size_t>(i + 1) +
         px * (static_cast<size_t>(j + 1) + py * static_cast<size_t>(k + 1));
}

CellKind BuildingMask::At(int i, int j, int k) const {
  if (i < -1 || j < -1 || k < -1 || i > cells_[0] || j > cells_[1] || k > cells_[2]) {
    return CellKind::kOutside;
  }
  return kinds_[IndexOf(i, j, k)];
}

float BuildingMask::Edge(int axis, int e) const {
  const auto a = static_cast<size_t>(axis);
  if (e <= -1) return -hull_m_[a];
  if (e > cells_[a]) return static_cast<float>(cells_[a]) * cell_m_[a] + hull_m_[a];
  return static_cast<float>(e) * cell_m_[a];
}

std::array<int, 2> BuildingMask::CentresIn(int axis, double lo, double hi, bool interior) const {
  const auto a = static_cast<size_t>(axis);
  const int n = cells_[a];
  // In double from the float cell size, as the server's cell map computes its centres.
  const double h = cell_m_[a];
  const double hull = hull_m_[a];
  const auto centre = [&](int e) {
    if (e < 0) return -0.5 * hull;
    if (e >= n) return n * h + 0.5 * hull;
    return (e + 0.5) * h;
  };
  int first = 0;
  int end = 0;
  bool found = false;
  for (int e = interior ? 0 : -1; e < (interior ? n : n + 1); ++e) {
    const double c = centre(e);
    if (c < lo || c > hi) continue;
    if (!found) first = e;
    found = true;
    end = e + 1;
  }
  return {first, found ? end : first};
}

void BuildingMask::MarkHull() {
  for (int k = -1; k <= cells_[2]; ++k) {
    for (int i = -1; i <= cells_[0]; ++i) {
      Cell(i, -1, k) = CellKind::kFloor;
      Cell(i, cells_[1], k) = CellKind::kCeiling;
    }
  }
}

void BuildingMask::MarkSpaces(const smoke::v1::RoomGeometry& geometry,
                              std::vector<uint8_t>* in_space) {
  in_space->assign(kinds_.size(), 0);
  const auto mark = [&](std::array<int, 2> x, std::array<int, 2> y, std::array<int, 2> z) {
    for (int k = z[0]; k < z[1]; ++k) {
      for (int j = y[0]; j < y[1]; ++j) {
        for (int i = x[0]; i < x[1]; ++i) {
          Cell(i, j, k) = CellKind::kAir;
          (*in_space)[IndexOf(i, j, k)] = 1;
        }
      }
    }
  };
  if (geometry.spaces().empty()) {  // one space: the whole grid
    mark({0, cells_[0]}, {0, cells_[1]}, {0, cells_[2]});
    return;
  }
  for (const smoke::v1::RoomGeometry::Space& space : geometry.spaces()) {
    const std::array<double, 3> lo = Lower(space.box_m());
    const std::array<double, 3> hi = Upper(space.box_m());
    mark(CentresIn(0, lo[0], hi[0], true), CentresIn(1, lo[1], hi[1], true),
         CentresIn(2, lo[2], hi[2], true));
  }
}

void BuildingMask::MarkSolids(const smoke::v1::RoomGeometry& geometry) {
  for (const smoke::v1::Box& box : geometry.solids()) {
    const std::array<double, 3> lo = Lower(box);
    const std::array<double, 3> hi = Upper(box);
    const std::array<int, 2> x = CentresIn(0, lo[0], hi[0], true);
    const std::array<int, 2> y = CentresIn(1, lo[1], hi[1], true);
    const std::array<int, 2> z = CentresIn(2, lo[2], hi[2], true);
    for (int k = z[0]; k < z[1]; ++k) {
      for (int j = y[0]; j < y[1]; ++j) {
        for (int i = x[0]; i < x[1]; ++i) Cell(i, j, k) = CellKind::kObstacle;
      }
    }
  }
}

void BuildingMask::MarkOpenings(const smoke::v1::RoomInfo& info,
                                const std::vector<uint8_t>& in_space) {
  absl::flat_hash_map<std::string, bool> open;
  for (const smoke::v1::OpeningState& state : info.status().openings()) {
    open[state.name()] = state.open();
  }
  for (const smoke::v1::RoomGeometry::Opening& o : info.geometry().openings()) {
    BuildingOpening opening;
    opening.name = o.name();
    opening.kind = o.kind();
    opening.internal = o.internal();
    const auto it = open.find(o.name());
    opening.open = it != open.end() && it->second;
    const std::array<double, 3> lo = Lower(o.box_m());
    const std::array<double, 3> hi = Upper(o.box_m());
    std::array<std::array<int, 2>, 3> range{};
    for (int a = 0; a < 3; ++a) {
      const auto s = static_cast<size_t>(a);
      range[s] = CentresIn(a, lo[s], hi[s], false);
      opening.min_m[s] = std::clamp(static_cast<float>(lo[s]), Edge(a, -1), Edge(a, cells_[s] + 1));
      opening.max_m[s] = std::clamp(static_cast<float>(hi[s]), Edge(a, -1), Edge(a, cells_[s] + 1));
    }
    const CellKind passes = opening.internal ? CellKind::kAir : CellKind::kOutside;
    const CellKind kind = opening.open ? passes : ClosedKind(opening.kind);
    for (int k = range[2][0]; k < range[2][1]; ++k) {
      for (int j = range[1][0]; j < range[1][1]; ++j) {
        for (int i = range[0][0]; i < range[0][1]; ++i) {
          const bool hull =
              i < 0 || j < 0 || k < 0 || i >= cells_[0] || j >= cells_[1] || k >= cells_[2];
          // An internal opening opens inner-wall cells; one to the outside, hull cells.
          const bool covers = opening.internal ? !hull && in_space[IndexOf(i, j, k)] == 0 : hull;
          if (covers) Cell(i, j, k) = kind;
        }
      }
    }
    openings_.push_back(std::move(opening));
  }
}

absl::StatusOr<BuildingMask> BuildingMask::FromRoomInfo(const smoke::v1::RoomInfo& info) {
  if (absl::Status status = CheckGrid(info); !status.ok()) return status;
  if (absl::Status status = CheckBoxes(info.geometry()); !status.ok()) return status;
  const auto h = static_cast<float>(info.cell_size_m());
  BuildingMask mask(
      {static_cast<int>(info.nx()), static_cast<int>(info.ny()), static_cast<int>(info.nz())},
      {h, h, h});
  mask.MarkHull();
  std::vector<uint8_t> in_space;
  mask.MarkSpaces(info.geometry(), &in_space);
  mask.MarkSolids(info.geometry());
  mask.MarkOpenings(info, in_space);
  return mask;
}

BuildingMask BuildingMask::WholeRoom(const std::array<float, 3>& room_size_m) {
  std::array<float, 3> size{};
  for (size_t a = 0; a < 3; ++a) {
    size[a] = std::isfinite(room_size_m[a]) && room_size_m[a] > 0.0f ? room_size_m[a] : 1.0f;
  }
  BuildingMask mask({1, 1, 1}, size);
  mask.MarkHull();
  mask.Cell(0, 0, 0) = CellKind::kAir;
  return mask;
}

}  // namespace smoke::render
