#include "server/sim/space_surface.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "server/physics/vent_flow.h"

namespace smoke::sim {

double SpaceSurface::area_m2() const { return AreaAboveM2(-1e300); }

double SpaceSurface::AreaAboveM2(double y_m) const {
  double area = 0.0;
  for (size_t n = 0; n < layers.size(); ++n) {
    const double bottom_m = (j_min + static_cast<double>(n)) * cell_size_m;
    const double top_m = bottom_m + cell_size_m;
    if (!(top_m >= y_m)) continue;
    const Layer& layer = layers[n];
    area += layer.ceiling_m2;
    area += layer.side_m2 * std::clamp((top_m - y_m) / cell_size_m, 0.0, 1.0);
    if (bottom_m >= y_m) area += layer.floor_m2;
  }
  return area;
}

double SpaceSurface::WallCoolingTimeS() const {
  const double area = area_m2();
  if (!(area > 0.0)) return 0.0;
  // rho_a cp of ambient air (1.2 kg/m^3, 1005 J/(kg K)).
  return 1.2 * 1005.0 * volume_m3 / (physics::kWallHeatTransferWPerM2K * area);
}

std::vector<SpaceSurface> SpaceSurfaces(const CellMap& cells) {
  const double h = cells.cell_size_m();
  const double face_m2 = h * h;
  const int64_t sides[4] = {1, -1, cells.stride_z(), -cells.stride_z()};
  std::vector<SpaceSurface> out;
  for (const CellMap::Space& space : cells.spaces()) {
    SpaceSurface s;
    s.cell_size_m = h;
    s.j_min = space.j_min;
    s.layers.resize(static_cast<size_t>(std::max(space.j_max - space.j_min, 0)));
    out.push_back(std::move(s));
  }
  const auto solid = [&](int64_t at) { return cells.Type(at) == CellType::kSolid ? face_m2 : 0.0; };
  for (int k = 0; k < cells.nz(); ++k) {
    for (int j = 0; j < cells.ny(); ++j) {
      for (int i = 0; i < cells.nx(); ++i) {
        const int64_t at = cells.Index(i, j, k);
        const int space = cells.SpaceOf(at);
        if (space < 0 || cells.Type(at) != CellType::kFree) continue;
        SpaceSurface& s = out[static_cast<size_t>(space)];
        s.volume_m3 += face_m2 * h;
        SpaceSurface::Layer& layer = s.layers[static_cast<size_t>(j - s.j_min)];
        layer.ceiling_m2 += solid(at + cells.stride_y());
        layer.floor_m2 += solid(at - cells.stride_y());
        for (const int64_t off : sides) layer.side_m2 += solid(at + off);
      }
    }
  }
  return out;
}

}  // namespace smoke::sim
