#include "server/service/room_geometry.h"

#include <string>

namespace smoke::service {
namespace {

smoke::v1::Vec3 Point(double x, double y, double z) {
  smoke::v1::Vec3 p;
  p.set_x(x);
  p.set_y(y);
  p.set_z(z);
  return p;
}

// The box whose cells run from `first` to `last` (inclusive), cell faces in metres.
smoke::v1::Box CellBox(sim::CellCoord first, sim::CellCoord last, double h) {
  smoke::v1::Box box;
  *box.mutable_min_m() = Point(first.i * h, first.j * h, first.k * h);
  *box.mutable_max_m() = Point((last.i + 1) * h, (last.j + 1) * h, (last.k + 1) * h);
  return box;
}

std::string SpaceName(const sim::CellMap& cells, int space) {
  return space >= 0 ? cells.spaces()[static_cast<size_t>(space)].name : std::string();
}

}  // namespace

smoke::v1::RoomGeometry DescribeGeometry(const smoke::v1::Scenario& scenario,
                                         const sim::CellMap& cells) {
  smoke::v1::RoomGeometry out;
  const smoke::v1::Room& room = scenario.room();
  const double h = cells.cell_size_m();
  if (room.spaces().empty()) {
    smoke::v1::RoomGeometry::Space* space = out.add_spaces();
    space->set_name(cells.spaces().front().name);
    *space->mutable_box_m()->mutable_min_m() = Point(0.0, 0.0, 0.0);
    *space->mutable_box_m()->mutable_max_m() =
        Point(cells.nx() * h, cells.ny() * h, cells.nz() * h);
  }
  for (const smoke::v1::Space& s : room.spaces()) {
    smoke::v1::RoomGeometry::Space* space = out.add_spaces();
    space->set_name(s.name());
    *space->mutable_box_m() = s.box_m();
  }
  *out.mutable_solids() = room.obstacles();
  for (size_t o = 0; o < cells.openings().size(); ++o) {
    const sim::CellMap::OpeningGeometry& g = cells.openings()[o];
    smoke::v1::RoomGeometry::Opening* opening = out.add_openings();
    opening->set_name(g.name);
    opening->set_kind(room.openings(static_cast<int>(o)).kind());
    opening->set_internal(g.internal);
    *opening->mutable_box_m() = CellBox(g.first_cell, g.last_cell, h);
    opening->set_space_a(SpaceName(cells, g.space_a));
    opening->set_space_b(SpaceName(cells, g.space_b));
  }
  for (const smoke::v1::Fire& fire : scenario.fires()) {
    smoke::v1::RoomGeometry::Point* point = out.add_fires();
    point->set_name(fire.name());
    *point->mutable_position_m() = fire.position_m();
  }
  for (const smoke::v1::Probe& probe : scenario.probes()) {
    smoke::v1::RoomGeometry::Point* point = out.add_probes();
    point->set_name(probe.name());
    *point->mutable_position_m() = probe.position_m();
  }
  return out;
}

}  // namespace smoke::service
