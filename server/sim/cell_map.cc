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
  for (int k = 0; k < map.nz_; ++k) {
    for (int j = 0; j < map.ny_; ++j) {
      for (int i = 0; i < map.nx_; ++i) map.types_[map.Index(i, j, k)] = CellType::kFree;
    }
  }

  // Obstacles: every interior cell whose centre lies inside the box.
  auto centre = [h](int c) { return (c + 0.5) * h; };
  for (const smoke::v1::Box& box : room.obstacles()) {
    for (int k = 0; k < map.nz_; ++k) {
      if (centre(k) < box.min_m().z() || centre(k) > box.max_m().z()) continue;
      for (int j = 0; j < map.ny_; ++j) {
        if (centre(j) < box.min_m().y() || centre(j) > box.max_m().y()) continue;
        for (int i = 0; i < map.nx_; ++i) {
          if (centre(i) < box.min_m().x() || centre(i) > box.max_m().x()) continue;
          map.types_[map.Index(i, j, k)] = CellType::kSolid;
        }
      }
    }
  }

  // Openings: the wall cells (every halo layer) whose centre lies inside the rectangle.
  for (int o = 0; o < room.openings_size(); ++o) {
    const smoke::v1::Opening& op = room.openings(o);
    OpeningCells cells_of;
    cells_of.name = op.name();
    cells_of.open = op.open();
    // The wall's normal axis and the interior coordinate of its first halo layer, its outward
    // direction, and which interior axes carry u and v.
    int normal_axis = 0, first = 0, outward = 0, u_axis = 0, v_axis = 1;
    const int n[3] = {map.nx_, map.ny_, map.nz_};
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
    for (int v = 0; v < n[v_axis]; ++v) {
      if (centre(v) < op.v_min_m() || centre(v) > op.v_max_m()) continue;
      for (int u = 0; u < n[u_axis]; ++u) {
        if (centre(u) < op.u_min_m() || centre(u) > op.u_max_m()) continue;
        for (int layer = 0; layer < kHalo; ++layer) {
          int c[3];
          c[normal_axis] = first + outward * layer;
          c[u_axis] = u;
          c[v_axis] = v;
          cells_of.wall_cells.push_back(map.Index(c[0], c[1], c[2]));
          cells_of.wall_cell_y.push_back(c[1]);
        }
      }
    }
    if (cells_of.wall_cells.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "room.openings[", o, "]: the rectangle covers no cell centre of its wall"));
    }
    cells_of.side_wall = v_axis == 1;
    if (cells_of.side_wall) {
      map.EnableFlow();
      map.has_side_wall_opening_ = true;
    }
    OpeningGeometry geometry;
    geometry.name = op.name();
    geometry.side_wall = v_axis == 1;
    geometry.open = op.open();
    if (geometry.side_wall) {
      const auto [lo, hi] = std::minmax_element(cells_of.wall_cell_y.begin(), cells_of.wall_cell_y.end());
      geometry.sill_m = *lo * static_cast<double>(map.cell_size_m_);
      geometry.head_m = (*hi + 1) * static_cast<double>(map.cell_size_m_);
      const auto rows = static_cast<size_t>(*hi - *lo + 1);
      // wall_cells holds the opening's cells in every halo layer.
      geometry.width_m = static_cast<double>(cells_of.wall_cells.size() / (rows * kHalo)) *
                         static_cast<double>(map.cell_size_m_);
    }
    map.ApplyOpening(cells_of);
    map.openings_.push_back(std::move(cells_of));
    map.geometry_.push_back(std::move(geometry));
  }
  return map;
}

void CellMap::ApplyOpening(const OpeningCells& opening) {
  bool changed = false;
  for (size_t c = 0; c < opening.wall_cells.size(); ++c) {
    const bool out = opening.open && opening.wall_cell_y[c] >= opening.inflow_below_j;
    CellType& type = types_[static_cast<size_t>(opening.wall_cells[c])];
    const CellType want = out ? CellType::kOpen : CellType::kSolid;
    changed = changed || type != want;
    type = want;
  }
  if (changed && opening.side_wall) {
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
  ++version_;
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
          vent_flow_[3 * static_cast<size_t>(at) + a] = static_cast<float>(std::clamp(v, -cap, cap));
        }
      }
    }
  }
  ComposeFlow();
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
  const double cap = outflow_cap_m_per_s_;
  for (size_t c = 0; c < outflow_.size(); ++c) {
    const double v = static_cast<double>(vent_flow_[c]) + static_cast<double>(compression_flow_[c]);
    outflow_[c] = static_cast<float>(std::clamp(v, -cap, cap));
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
      if (types_[static_cast<size_t>(at)] != CellType::kFree || !std::isnan(psi[static_cast<size_t>(at)])) continue;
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
  // Flux conservation per cell: the flux (psi_c - psi_nb) h out through each open face equals
  // the cell's share of the unit source, 1 / cells: A psi = b with (A psi)_c = sum over its
  // free and sink neighbours of (psi_c - psi_nb), b = 1 / (cells h). A is symmetric positive
  // definite (the sink pins psi), so conjugate gradients converge.
  const double b = 1.0 / (static_cast<double>(cells.size()) * static_cast<double>(cell_size_m_));
  for (int64_t at : cells) psi[static_cast<size_t>(at)] = 0.0;
  std::vector<double> r(n, 0.0), p(n, 0.0), ap(n, 0.0);
  double rr = 0.0;
  for (int64_t at : cells) {
    r[static_cast<size_t>(at)] = b;
    p[static_cast<size_t>(at)] = b;
    rr += b * b;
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
    for (int j = ny_ - 1; j >= 0; --j) {
      const double depth_m = (ny_ - j - 0.5) * h;  // of the cell centre below the ceiling
      const double profile = 1.0 - depth_m / thickness_m;
      if (!(profile > 0.0)) break;
      for (int k = 0; k < nz_; ++k) {
        for (int i = 0; i < nx_; ++i) {
          const int64_t index = Index(i, j, k);
          if (types_[static_cast<size_t>(index)] != CellType::kFree) continue;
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
  ++version_;
}

CellCoord CellMap::CoordOf(int64_t index) const {
  const int64_t k = index / stride_z();
  const int64_t rest = index - k * stride_z();
  const int64_t j = rest / stride_y();
  const int64_t i = rest - j * stride_y();
  return {static_cast<int>(i) - kHalo, static_cast<int>(j) - kHalo, static_cast<int>(k) - kHalo};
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
