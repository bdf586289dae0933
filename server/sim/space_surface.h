// SpaceSurface: the volume of each space of a CellMap and its bounding surface by cell layer, for
// the heat a smoke layer loses to its walls. The volume is the space's free cells; the surface
// the faces between them and solid cells (walls, closed openings, obstacles), so a box room's
// is 2 (xy + yz + xz) less its open openings.
//
//   std::vector<SpaceSurface> surfaces = SpaceSurfaces(cells);
//   double a = surfaces[0].AreaAboveM2(interface_m);  // ceiling + walls above the interface
//   double tau_s = surfaces[0].WallCoolingTimeS();     // 72 s for a 4 x 3 x 4 m room
//
// Read from the cell types when called (a door that opens later still counts as wall: its area
// is small against the room's); pure.
#ifndef SMOKE_SERVER_SIM_SPACE_SURFACE_H_
#define SMOKE_SERVER_SIM_SPACE_SURFACE_H_

#include <vector>

#include "server/sim/cell_map.h"

namespace smoke::sim {

struct SpaceSurface {
  // The solid faces of the space's cells in one cell layer, m^2.
  struct Layer {
    double ceiling_m2 = 0.0;  // facing up, at the layer's top
    double side_m2 = 0.0;     // facing sideways, over the layer's height
    double floor_m2 = 0.0;    // facing down, at the layer's bottom
  };
  double cell_size_m = 0.0;
  int j_min = 0;  // the space's lowest cell layer
  double volume_m3 = 0.0;
  std::vector<Layer> layers;  // [j - j_min]

  double area_m2() const;
  // The area at or above height `y_m` (room frame): the ceilings and floors above it, and the
  // side faces above it (a layer's spread evenly over its height).
  double AreaAboveM2(double y_m) const;
  // The time constant of the space's gas, well mixed, losing heat to its surface at
  // physics::kWallHeatTransferWPerM2K: rho_a cp V / (hw A), seconds; 0 without a surface.
  double WallCoolingTimeS() const;
};

// One entry per CellMap::spaces(), in that order.
std::vector<SpaceSurface> SpaceSurfaces(const CellMap& cells);

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_SPACE_SURFACE_H_
