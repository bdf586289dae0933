#include "server/sim/cell_map.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "server/physics/plume.h"

namespace smoke::sim {
namespace {

absl::Status CheckPositive(absl::string_view field, double value) {
  if (std::isfinite(value) && value > 0.0) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(field, ": must be finite and > 0, got ", value));
}

}  // namespace

double CellMap::CellsAlong(double extent_m, double cell_m) {
  return std::max(1.0, std::floor(extent_m / cell_m + 1e-3));
}

absl::StatusOr<CellMap> CellMap::Build(const smoke::v1::Room& room) {
  for (auto [field, value] : {std::pair{"room.size_m.x", room.size_m().x()},
                              std::pair{"room.size_m.y", room.size_m().y()},
                              std::pair{"room.size_m.z", room.size_m().z()},
                              std::pair{"room.cell_size_m", room.cell_size_m()}}) {
    if (absl::Status st = CheckPositive(field, value); !st.ok()) return st;
  }
  const double h = room.cell_size_m();
  const double cells = CellsAlong(room.size_m().x(), h) * CellsAlong(room.size_m().y(), h) *
                       CellsAlong(room.size_m().z(), h);
  if (cells > static_cast<double>(kMaxInteriorCells)) {
    return absl::InvalidArgumentError(absl::StrCat("room.cell_size_m: a grid of ", cells,
                                                   " cells exceeds the limit of ",
                                                   kMaxInteriorCells, " cells"));
  }

  CellMap map;
  map.nx_ = static_cast<int>(CellsAlong(room.size_m().x(), h));
  map.ny_ = static_cast<int>(CellsAlong(room.size_m().y(), h));
  map.nz_ = static_cast<int>(CellsAlong(room.size_m().z(), h));
  map.cell_size_m_ = static_cast<float>(h);
  map.inv_cell_size_ = static_cast<float>(1.0 / h);
  map.types_.assign(static_cast<size_t>(map.padded_cells()), CellType::kSolid);
  map.space_of_.assign(static_cast<size_t>(map.padded_cells()), int8_t{-1});
  if (absl::Status st = map.MarkSpaces(room); !st.ok()) return st;
  map.MarkObstacles(room);
  for (int o = 0; o < room.openings_size(); ++o) {
    const smoke::v1::Opening& op = room.openings(o);
    const bool internal = op.wall() == smoke::v1::WALL_UNSPECIFIED && op.has_box_m();
    absl::Status st = internal ? map.AddInternalOpening(op, o) : map.AddWallOpening(op, o);
    if (!st.ok()) return st;
  }
  return map;
}

namespace {

// The interior cells [first, last) along one axis whose centre (c + 0.5) h lies in [lo, hi].
std::pair<int, int> CentresIn(double lo, double hi, double h, int n) {
  // A clamped estimate first (in double: lo and hi may be anything), then the rule itself.
  const auto near = [n](double c) {
    return c >= 0.0 ? static_cast<int>(std::min(c, static_cast<double>(n))) : 0;  // NaN: 0
  };
  int begin = near(std::ceil(lo / h - 0.5));
  int last = std::max(begin, near(std::floor(hi / h - 0.5) + 1.0));
  while (begin > 0 && (begin - 0.5) * h >= lo) --begin;
  while (begin < n && (begin + 0.5) * h < lo) ++begin;
  last = std::max(last, begin);
  while (last < n && (last + 0.5) * h <= hi) ++last;
  while (last > begin && (last - 0.5) * h > hi) --last;
  return {begin, last};
}

}  // namespace

absl::Status CellMap::MarkSpaces(const smoke::v1::Room& room) {
  const double h = cell_size_m_;
  if (room.spaces_size() > kMaxSpaces) {
    return absl::InvalidArgumentError(
        absl::StrCat("room.spaces: at most ", kMaxSpaces, " spaces, got ", room.spaces_size()));
  }
  if (room.spaces().empty()) {
    spaces_.push_back({room.name().empty() ? "room" : room.name(), 0, ny_});
    for (int k = 0; k < nz_; ++k) {
      for (int j = 0; j < ny_; ++j) {
        for (int i = 0; i < nx_; ++i) {
          types_[static_cast<size_t>(Index(i, j, k))] = CellType::kFree;
          space_of_[static_cast<size_t>(Index(i, j, k))] = 0;
        }
      }
    }
    return absl::OkStatus();
  }
  for (int s = 0; s < room.spaces_size(); ++s) {
    const smoke::v1::Box& box = room.spaces(s).box_m();
    const auto [i0, i1] = CentresIn(box.min_m().x(), box.max_m().x(), h, nx_);
    const auto [j0, j1] = CentresIn(box.min_m().y(), box.max_m().y(), h, ny_);
    const auto [k0, k1] = CentresIn(box.min_m().z(), box.max_m().z(), h, nz_);
    if (i0 == i1 || j0 == j1 || k0 == k1) {
      return absl::InvalidArgumentError(
          absl::StrCat("room.spaces[", s, "].box_m: covers no cell centre"));
    }
    spaces_.push_back({room.spaces(s).name(), j0, j1});
    for (int k = k0; k < k1; ++k) {
      for (int j = j0; j < j1; ++j) {
        for (int i = i0; i < i1; ++i) {
          const auto at = static_cast<size_t>(Index(i, j, k));
          if (space_of_[at] >= 0) continue;  // an earlier space's
          space_of_[at] = static_cast<int8_t>(s);
          types_[at] = CellType::kFree;
        }
      }
    }
  }
  return absl::OkStatus();
}

void CellMap::MarkObstacles(const smoke::v1::Room& room) {
  // Every interior cell whose centre lies inside the box.
  const double h = cell_size_m_;
  for (const smoke::v1::Box& box : room.obstacles()) {
    const auto [i0, i1] = CentresIn(box.min_m().x(), box.max_m().x(), h, nx_);
    const auto [j0, j1] = CentresIn(box.min_m().y(), box.max_m().y(), h, ny_);
    const auto [k0, k1] = CentresIn(box.min_m().z(), box.max_m().z(), h, nz_);
    for (int k = k0; k < k1; ++k) {
      for (int j = j0; j < j1; ++j) {
        for (int i = i0; i < i1; ++i)
          types_[static_cast<size_t>(Index(i, j, k))] = CellType::kSolid;
      }
    }
  }
}

absl::Status CellMap::AddWallOpening(const smoke::v1::Opening& op, int o) {
  // The wall cells (every halo layer) whose centre lies inside the rectangle.
  const double h = cell_size_m_;
  OpeningCells cells_of;
  cells_of.name = op.name();
  cells_of.open = op.open();
  // The wall's normal axis and the interior coordinate of its first halo layer, its outward
  // direction, and which interior axes carry u and v.
  int normal_axis = 0, first = 0, outward = 0, u_axis = 0, v_axis = 1;
  const int n[3] = {nx_, ny_, nz_};
  // clang-format off
  switch (op.wall()) {
    case smoke::v1::WALL_X_MIN: normal_axis = 0; first = -1; outward = -1; u_axis = 2; v_axis = 1; break;
    case smoke::v1::WALL_X_MAX: normal_axis = 0; first = n[0]; outward = 1; u_axis = 2; v_axis = 1; break;
    case smoke::v1::WALL_Z_MIN: normal_axis = 2; first = -1; outward = -1; u_axis = 0; v_axis = 1; break;
    case smoke::v1::WALL_Z_MAX: normal_axis = 2; first = n[2]; outward = 1; u_axis = 0; v_axis = 1; break;
    case smoke::v1::WALL_FLOOR: normal_axis = 1; first = -1; outward = -1; u_axis = 0; v_axis = 2; break;
    case smoke::v1::WALL_CEILING: normal_axis = 1; first = n[1]; outward = 1; u_axis = 0; v_axis = 2; break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat("room.openings[", o, "].wall: must name a wall"));
  }
  // clang-format on
  std::vector<int> behind(spaces_.size(), 0);  // free cells of each space behind it
  const auto [v0, v1] = CentresIn(op.v_min_m(), op.v_max_m(), h, n[v_axis]);
  const auto [u0, u1] = CentresIn(op.u_min_m(), op.u_max_m(), h, n[u_axis]);
  for (int v = v0; v < v1; ++v) {
    for (int u = u0; u < u1; ++u) {
      int c[3];
      c[u_axis] = u;
      c[v_axis] = v;
      c[normal_axis] = first - outward;  // the interior cell behind the wall cell
      const auto inside = static_cast<size_t>(Index(c[0], c[1], c[2]));
      if (types_[inside] == CellType::kFree && space_of_[inside] >= 0) ++behind[space_of_[inside]];
      for (int layer = 0; layer < kHalo; ++layer) {
        c[normal_axis] = first + outward * layer;
        cells_of.wall_cells.push_back(Index(c[0], c[1], c[2]));
        cells_of.wall_cell_y.push_back(c[1]);
      }
    }
  }
  if (cells_of.wall_cells.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("room.openings[", o, "]: the rectangle covers no cell centre of its wall"));
  }
  cells_of.side_wall = v_axis == 1;
  if (cells_of.side_wall) {
    EnableFlow();
    has_side_wall_opening_ = true;
  }
  OpeningGeometry geometry;
  geometry.name = op.name();
  geometry.side_wall = v_axis == 1;
  geometry.open = op.open();
  const auto most = std::max_element(behind.begin(), behind.end());
  geometry.space_a =
      most != behind.end() && *most > 0 ? static_cast<int>(most - behind.begin()) : -1;
  if (geometry.side_wall) {
    const auto [lo, hi] =
        std::minmax_element(cells_of.wall_cell_y.begin(), cells_of.wall_cell_y.end());
    geometry.sill_m = *lo * h;
    geometry.head_m = (*hi + 1) * h;
    const auto rows = static_cast<size_t>(*hi - *lo + 1);
    // wall_cells holds the opening's cells in every halo layer.
    geometry.width_m = static_cast<double>(cells_of.wall_cells.size() / (rows * kHalo)) * h;
  }
  SetCellBox(cells_of, &geometry);
  ApplyOpening(cells_of);
  openings_.push_back(std::move(cells_of));
  geometry_.push_back(std::move(geometry));
  return absl::OkStatus();
}

absl::Status CellMap::AddInternalOpening(const smoke::v1::Opening& op, int o) {
  const double h = cell_size_m_;
  const smoke::v1::Box& box = op.box_m();
  OpeningCells cells_of;
  cells_of.name = op.name();
  cells_of.open = op.open();
  cells_of.internal = true;
  const auto [i0, i1] = CentresIn(box.min_m().x(), box.max_m().x(), h, nx_);
  const auto [j0, j1] = CentresIn(box.min_m().y(), box.max_m().y(), h, ny_);
  const auto [k0, k1] = CentresIn(box.min_m().z(), box.max_m().z(), h, nz_);
  std::vector<int> faces(spaces_.size(), 0);  // cell faces each space shares with it
  const int64_t offsets[6] = {1, -1, stride_y(), -stride_y(), stride_z(), -stride_z()};
  for (int k = k0; k < k1; ++k) {
    for (int j = j0; j < j1; ++j) {
      for (int i = i0; i < i1; ++i) {
        const int64_t at = Index(i, j, k);
        if (space_of_[static_cast<size_t>(at)] >= 0) continue;  // air already, not inner wall
        cells_of.wall_cells.push_back(at);
        cells_of.wall_cell_y.push_back(j);
        for (int64_t off : offsets) {
          const int s = space_of_[static_cast<size_t>(at + off)];
          if (s >= 0 && types_[static_cast<size_t>(at + off)] == CellType::kFree) ++faces[s];
        }
      }
    }
  }
  const std::string path = absl::StrCat("room.openings[", o, "].box_m");
  if (cells_of.wall_cells.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        path, ": holds no inner-wall cell (a cell whose centre lies in the box and in no space)"));
  }
  OpeningGeometry geometry;
  geometry.name = op.name();
  geometry.internal = true;
  geometry.open = op.open();
  for (int pick = 0; pick < 2; ++pick) {
    const auto most = std::max_element(faces.begin(), faces.end());
    if (*most == 0) break;
    (pick == 0 ? geometry.space_a : geometry.space_b) = static_cast<int>(most - faces.begin());
    *most = 0;
  }
  if (geometry.space_b < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        path, ": its inner-wall cells touch ", geometry.space_a < 0 ? "no space" : "only one space",
        "; an internal opening joins two"));
  }
  const auto [lo, hi] =
      std::minmax_element(cells_of.wall_cell_y.begin(), cells_of.wall_cell_y.end());
  geometry.sill_m = *lo * h;
  geometry.head_m = (*hi + 1) * h;
  // Along the wall: the longer of its two horizontal extents (the other is the wall's depth).
  int extent[2][2] = {{nx_, -1}, {nz_, -1}};  // min, max of i and of k
  for (const int64_t at : cells_of.wall_cells) {
    const CellCoord c = CoordOf(at);
    extent[0][0] = std::min(extent[0][0], c.i);
    extent[0][1] = std::max(extent[0][1], c.i);
    extent[1][0] = std::min(extent[1][0], c.k);
    extent[1][1] = std::max(extent[1][1], c.k);
  }
  geometry.width_m = std::max(extent[0][1] - extent[0][0], extent[1][1] - extent[1][0]) * h + h;
  inner_opening_cells_.insert(inner_opening_cells_.end(), cells_of.wall_cells.begin(),
                              cells_of.wall_cells.end());
  std::sort(inner_opening_cells_.begin(), inner_opening_cells_.end());
  SetCellBox(cells_of, &geometry);
  ApplyOpening(cells_of);
  openings_.push_back(std::move(cells_of));
  geometry_.push_back(std::move(geometry));
  return absl::OkStatus();
}

void CellMap::SetCellBox(const OpeningCells& cells, OpeningGeometry* geometry) const {
  geometry->first_cell = CoordOf(cells.wall_cells.front());
  geometry->last_cell = geometry->first_cell;
  // A wall opening lists each cell in every halo layer, layer 0 first: its first layer only.
  for (size_t c = 0; c < cells.wall_cells.size(); c += cells.internal ? 1 : kHalo) {
    const CellCoord at = CoordOf(cells.wall_cells[c]);
    CellCoord& lo = geometry->first_cell;
    CellCoord& hi = geometry->last_cell;
    lo = {std::min(lo.i, at.i), std::min(lo.j, at.j), std::min(lo.k, at.k)};
    hi = {std::max(hi.i, at.i), std::max(hi.j, at.j), std::max(hi.k, at.k)};
  }
}

void CellMap::ApplyOpening(const OpeningCells& opening) {
  bool changed = false;
  for (size_t c = 0; c < opening.wall_cells.size(); ++c) {
    const bool out = opening.open && opening.wall_cell_y[c] >= opening.inflow_below_j;
    CellType& type = types_[static_cast<size_t>(opening.wall_cells[c])];
    const CellType passes = opening.internal ? CellType::kFree : CellType::kOpen;
    const CellType want = out ? passes : CellType::kSolid;
    changed = changed || type != want;
    type = want;
  }
  if (changed && (opening.side_wall || opening.internal)) {
    // The next SetVentFlux solves the flow for the new openings; until then there is none.
    vent_potential_stale_ = true;
    std::fill(vent_flow_.begin(), vent_flow_.end(), 0.0f);
    vent_flux_m3_per_s_ = 0.0;
    ComposeFlow();
  }
}

void CellMap::SetNeutralPlane(size_t index, double neutral_plane_m) {
  OpeningCells& opening = openings_[index];
  if (!geometry_[index].side_wall) return;
  // Cells whose centre, (j + 0.5) h, lies below the plane.
  const double cells = neutral_plane_m / static_cast<double>(cell_size_m_) - 0.5;
  const int below = std::isfinite(cells) ? static_cast<int>(std::ceil(std::clamp(cells, -1.0, 1e6)))
                                         : (cells > 0 ? 1000000 : -1);
  opening.neutral_plane_m = neutral_plane_m;
  if (below == opening.inflow_below_j) return;
  opening.inflow_below_j = below;
  if (opening.open) {
    ApplyOpening(opening);
    ++version_;
  }
}

void CellMap::SetVentFlux(double flux_m3_per_s) {
  if (!has_side_wall_opening_) return;  // (a room with one has outflow_ laid out)
  const double flux = flux_m3_per_s > 0.0 ? flux_m3_per_s : 0.0;  // NaN too
  if (flux == vent_flux_m3_per_s_ && (flux == 0.0 || !vent_potential_stale_)) return;
  vent_flux_m3_per_s_ = flux;
  std::fill(vent_flow_.begin(), vent_flow_.end(), 0.0f);
  if (flux != 0.0 && vent_potential_stale_) SolveVentPotential();  // a stale one waits for a flux
  if (flux == 0.0 || vent_potential_.empty()) {
    ComposeFlow();
    return;
  }
  const double h = cell_size_m_;
  const double cap = outflow_cap_m_per_s_;
  const int64_t strides[3] = {1, stride_y(), stride_z()};
  for (int k = 0; k < nz_; ++k) {
    for (int j = 0; j < ny_; ++j) {
      for (int i = 0; i < nx_; ++i) {
        const int64_t at = Index(i, j, k);
        if (types_[static_cast<size_t>(at)] != CellType::kFree) continue;
        const double psi = vent_potential_[static_cast<size_t>(at)];
        if (std::isnan(psi)) continue;  // cut off from every opening
        // The velocity through the face towards neighbour `nb`: (psi - psi_nb) / h per unit
        // flux through a free or sink neighbour, none through anything else.
        const auto face = [&](int64_t nb) {
          const double other = vent_potential_[static_cast<size_t>(nb)];
          return std::isnan(other) ? 0.0 : (psi - other) / h;
        };
        for (size_t a = 0; a < 3; ++a) {
          const double v = flux * 0.5 * (face(at + strides[a]) - face(at - strides[a]));
          vent_flow_[3 * static_cast<size_t>(at) + a] =
              static_cast<float>(std::clamp(v, -cap, cap));
        }
      }
    }
  }
  ComposeFlow();
}

void CellMap::SetVentSourceSpaces(const std::vector<bool>& sources) {
  // One space, or every space a source: the same as no choice.
  const bool all = std::all_of(sources.begin(), sources.end(), [](bool v) { return v; });
  std::vector<bool> want =
      all || spaces_.size() < 2 || sources.size() != spaces_.size() ? std::vector<bool>{} : sources;
  if (want == vent_sources_) return;
  vent_sources_ = std::move(want);
  vent_potential_stale_ = true;
}

void CellMap::EnableFlow() {
  if (!outflow_.empty()) return;
  const size_t n = 3 * static_cast<size_t>(padded_cells());
  outflow_.assign(n, 0.0f);
  vent_flow_.assign(n, 0.0f);
}

void CellMap::EnableCompressionFlow() {
  EnableFlow();
  if (compression_flow_.empty()) compression_flow_.assign(outflow_.size(), 0.0f);
}

void CellMap::SetCompressionFlow(const std::vector<float>& velocity) {
  if (compression_flow_.empty() || velocity.size() != compression_flow_.size()) return;
  if (velocity == compression_flow_) return;
  compression_flow_ = velocity;
  ComposeFlow();
}

void CellMap::ComposeFlow() {
  if (compression_flow_.empty()) {
    if (outflow_ != vent_flow_) {
      outflow_ = vent_flow_;
      ++flow_version_;
    }
    return;
  }
  // In float: the sum of two floats rounds the same in either precision, and the loop then
  // vectorises (it runs over every padded cell at each density re-read).
  const auto cap = static_cast<float>(std::min(outflow_cap_m_per_s_, 1e30));
  const float* vent = vent_flow_.data();
  const float* compression = compression_flow_.data();
  float* out = outflow_.data();
  for (size_t c = 0; c < outflow_.size(); ++c) {
    out[c] = std::clamp(vent[c] + compression[c], -cap, cap);
  }
  ++flow_version_;
}

void CellMap::SolveVentPotential() {
  vent_potential_stale_ = false;
  vent_potential_.clear();
  // psi per padded cell: NaN where no flow passes (walls, floor and ceiling openings, free cells
  // cut off from every sink), 0 in the sink (open side-wall cells), the unknown elsewhere.
  const size_t n = static_cast<size_t>(padded_cells());
  const double kNone = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> psi(n, kNone);
  std::vector<int64_t> sinks;
  for (const OpeningCells& opening : openings_) {
    if (!opening.side_wall) continue;
    for (int64_t at : opening.wall_cells) {
      if (types_[static_cast<size_t>(at)] == CellType::kOpen) {
        psi[static_cast<size_t>(at)] = 0.0;
        sinks.push_back(at);
      }
    }
  }
  // The free cells connected to a sink (flood fill through free cells).
  const int64_t offsets[6] = {1, -1, stride_y(), -stride_y(), stride_z(), -stride_z()};
  std::vector<int64_t> cells;
  for (int64_t sink : sinks) {
    for (int64_t off : offsets) {
      const int64_t at = sink + off;
      if (at < 0 || at >= padded_cells()) continue;
      if (types_[static_cast<size_t>(at)] != CellType::kFree ||
          !std::isnan(psi[static_cast<size_t>(at)]))
        continue;
      psi[static_cast<size_t>(at)] = 1.0;  // reached (the solve starts from 0 below)
      cells.push_back(at);
    }
  }
  for (size_t c = 0; c < cells.size(); ++c) {
    for (int64_t off : offsets) {
      const auto at = static_cast<size_t>(cells[c] + off);  // free cells never touch the outer halo
      if (types_[at] != CellType::kFree || !std::isnan(psi[at])) continue;
      psi[at] = 1.0;
      cells.push_back(static_cast<int64_t>(at));
    }
  }
  if (cells.empty()) return;
  // The source lies in the cells of the source spaces (every connected cell when none of them
  // is connected).
  const auto is_source = [&](int64_t at) {
    const int s = space_of_[static_cast<size_t>(at)];
    return vent_sources_.empty() || (s >= 0 && vent_sources_[static_cast<size_t>(s)]);
  };
  const auto sources = static_cast<size_t>(std::count_if(cells.begin(), cells.end(), is_source));
  const bool everywhere = sources == 0;
  // Flux conservation per cell: the flux (psi_c - psi_nb) h out through each open face equals
  // the cell's share of the unit source, 1 / sources in a source cell, 0 elsewhere: A psi = b
  // with (A psi)_c = sum over its free and sink neighbours of (psi_c - psi_nb),
  // b = 1 / (sources h). A is symmetric positive definite (the sink pins psi), so conjugate
  // gradients converge.
  const double b = 1.0 / (static_cast<double>(everywhere ? cells.size() : sources) *
                          static_cast<double>(cell_size_m_));
  for (int64_t at : cells) psi[static_cast<size_t>(at)] = 0.0;
  std::vector<double> r(n, 0.0), p(n, 0.0), ap(n, 0.0);
  double rr = 0.0;
  for (int64_t at : cells) {
    const double share = everywhere || is_source(at) ? b : 0.0;
    r[static_cast<size_t>(at)] = share;
    p[static_cast<size_t>(at)] = share;
    rr += share * share;
  }
  const double tolerance = rr * 1e-16;
  for (int it = 0; it < kVentSolveMaxIterations && rr > tolerance; ++it) {
    double pap = 0.0;
    for (int64_t at : cells) {
      const auto c = static_cast<size_t>(at);
      double sum = 0.0;
      for (int64_t off : offsets) {
        const auto nb = static_cast<size_t>(at + off);
        if (std::isnan(psi[nb])) continue;
        sum += p[c] - (types_[nb] == CellType::kFree ? p[nb] : 0.0);
      }
      ap[c] = sum;
      pap += p[c] * sum;
    }
    const double alpha = rr / pap;
    double next = 0.0;
    for (int64_t at : cells) {
      const auto c = static_cast<size_t>(at);
      psi[c] += alpha * p[c];
      r[c] -= alpha * ap[c];
      next += r[c] * r[c];
    }
    const double beta = next / rr;
    rr = next;
    for (int64_t at : cells) {
      const auto c = static_cast<size_t>(at);
      p[c] = r[c] + beta * p[c];
    }
  }
  vent_potential_ = std::move(psi);
}

void CellMap::EnableCeilingJets() {
  if (jet_.empty()) jet_.assign(2 * static_cast<size_t>(padded_cells()), 0.0f);
}

void CellMap::SetCeilingJets(const std::vector<CeilingJetSource>& sources,
                             double max_speed_m_per_s) {
  if (jet_.empty()) return;
  if (sources == jet_sources_ && max_speed_m_per_s == jet_max_speed_m_per_s_) return;
  jet_sources_ = sources;
  jet_max_speed_m_per_s_ = max_speed_m_per_s;
  std::fill(jet_.begin(), jet_.end(), 0.0f);
  const double h = cell_size_m_;
  const double cap = std::max(0.0, max_speed_m_per_s);
  for (const CeilingJetSource& source : sources) {
    const double thickness_m = physics::kCeilingJetThicknessOfHeight * source.height_m;
    const int top = spaces_[static_cast<size_t>(source.space)].j_max;
    for (int j = top - 1; j >= 0; --j) {
      const double depth_m = (top - j - 0.5) * h;  // of the cell centre below the ceiling
      const double profile = 1.0 - depth_m / thickness_m;
      if (!(profile > 0.0)) break;
      for (int k = 0; k < nz_; ++k) {
        for (int i = 0; i < nx_; ++i) {
          const int64_t index = Index(i, j, k);
          if (types_[static_cast<size_t>(index)] != CellType::kFree ||
              space_of_[static_cast<size_t>(index)] != source.space) {
            continue;
          }
          const double dx = (i + 0.5) * h - source.x_m;
          const double dz = (k + 0.5) * h - source.z_m;
          const double r = std::hypot(dx, dz);
          if (!(r > 0.0)) continue;
          const double u =
              profile * physics::CeilingJetVelocityMPerS(source.hrr_kw, source.height_m, r) / r;
          float* v = jet_.data() + 2 * static_cast<size_t>(index);
          v[0] = static_cast<float>(std::clamp(static_cast<double>(v[0]) + u * dx, -cap, cap));
          v[1] = static_cast<float>(std::clamp(static_cast<double>(v[1]) + u * dz, -cap, cap));
        }
      }
    }
  }
  ++flow_version_;  // no cell changed type
}

CellCoord CellMap::CoordOf(int64_t index) const {
  const int64_t k = index / stride_z();
  const int64_t rest = index - k * stride_z();
  const int64_t j = rest / stride_y();
  const int64_t i = rest - j * stride_y();
  return {static_cast<int>(i) - kHalo, static_cast<int>(j) - kHalo, static_cast<int>(k) - kHalo};
}

int64_t CellMap::FreeCells() const {
  int64_t free = 0;
  for (const uint32_t n : FreeCellsPerLayer()) free += n;
  return free;
}

std::vector<uint32_t> CellMap::FreeCellsPerLayer() const {
  std::vector<uint32_t> free(static_cast<size_t>(padded_y()), 0);
  for (int k = 0; k < nz_; ++k) {
    for (int j = 0; j < ny_; ++j) {
      for (int i = 0; i < nx_; ++i) {
        if (Type(Index(i, j, k)) == CellType::kFree) ++free[static_cast<size_t>(j + kHalo)];
      }
    }
  }
  return free;
}

absl::Status CellMap::SetOpening(absl::string_view name, bool open) {
  for (OpeningCells& opening : openings_) {
    if (opening.name != name) continue;
    if (opening.open != open) {
      opening.open = open;
      geometry_[static_cast<size_t>(&opening - openings_.data())].open = open;
      ApplyOpening(opening);
      ++version_;
    }
    return absl::OkStatus();
  }
  return absl::NotFoundError(absl::StrCat("no opening named \"", name, "\""));
}

absl::StatusOr<bool> CellMap::IsOpen(absl::string_view name) const {
  for (const OpeningCells& opening : openings_) {
    if (opening.name == name) return opening.open;
  }
  return absl::NotFoundError(absl::StrCat("no opening named \"", name, "\""));
}

}  // namespace smoke::sim
