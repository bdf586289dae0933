// RoomGeometry: what a client draws of a room (service.proto RoomGeometry), described from its
// scenario and its cell map: the spaces (a room without spaces is one, the whole room), the
// solids, the openings with the cells they cover and the spaces they join, the burners and the
// probes. Fixed for the room's lifetime; GetRoom and CreateRoom return it in RoomInfo.
//
//   smoke::v1::RoomGeometry geometry = DescribeGeometry(scenario, sim.cells());
//
// Thread-safety: a pure function of its arguments.
#ifndef SMOKE_SERVER_SERVICE_ROOM_GEOMETRY_H_
#define SMOKE_SERVER_SERVICE_ROOM_GEOMETRY_H_

#include "server/sim/cell_map.h"
#include "smoke/v1/scenario.pb.h"
#include "smoke/v1/service.pb.h"

namespace smoke::service {

// `cells` must be CellMap::Build(scenario.room()) (the scenario validated).
smoke::v1::RoomGeometry DescribeGeometry(const smoke::v1::Scenario& scenario,
                                         const sim::CellMap& cells);

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_ROOM_GEOMETRY_H_
