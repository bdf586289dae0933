// Scenario validator: the checks a Scenario must pass before it reaches the simulation, whether it
// came from a `.textproto` file or an RPC. After ValidateScenario returns OK:
//   * smoke::sim::CellMap::Build(scenario.room()) and
//     smoke::sim::ModelParams::FromSettings(scenario.settings()) succeed;
//   * every fire and probe sits in a free cell of a space of that map, and every opening to the
//     outside has a free cell of a space behind it;
//   * every event names an existing fire or opening, and events are in time order.
//
//   if (absl::Status st = smoke::scenario::ValidateScenario(scenario); !st.ok()) {
//     return st;  // InvalidArgument "fires[1].position_m: inside obstacle (solid cell)"
//   }
//
// Errors: InvalidArgument whose message starts with the path of the offending field, written as
// in text format with repeated fields indexed from 0 ("room.openings[2].u_max_m: ..."), then the
// rule and the value found. Only the FIRST problem is returned. Checks run in the order of the
// Scenario fields: room (a mesh not yet resolved into obstacles, see mesh_import.h; size, cell
// size, grid limit, obstacles, spaces, openings, then the openings against the cell map),
// settings, fires, events, probes; within a repeated field, in element order. A room whose grid would exceed
// CellMap::kMaxInteriorCells is rejected (InvalidArgument, not ResourceExhausted: it is the
// scenario that is wrong, and nothing is allocated before the check).
//
// Cost: builds one CellMap of the room (as large as the room's grid, at most
// kMaxInteriorCells padded cells), then discards it.
//
// Thread-safety: stateless; safe to call concurrently.
#ifndef SMOKE_SERVER_SCENARIO_SCENARIO_VALIDATOR_H_
#define SMOKE_SERVER_SCENARIO_SCENARIO_VALIDATOR_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::scenario {

// Returns OK when `scenario` satisfies every rule in proto/smoke/v1/scenario.proto and
// scenarios/README.md; otherwise InvalidArgument describing the first violation.
absl::Status ValidateScenario(const smoke::v1::Scenario& scenario);

// What a valid scenario may not mean: each a field path and what is odd about it, in the form
// of an error ("room.spaces[2]: ..."), none of them a reason to refuse the scenario. Today:
// a space of a building with fires that no fire burns in and nothing joins, directly or through
// other spaces, to a space with a fire (neither an internal opening, open or closed since an
// event may open it, nor free cells that touch), so no smoke ever reaches it. Precondition: ValidateScenario(scenario) is OK (it
// builds the same cell map). Thread-safe.
std::vector<std::string> ScenarioWarnings(const smoke::v1::Scenario& scenario);

}  // namespace smoke::scenario

#endif  // SMOKE_SERVER_SCENARIO_SCENARIO_VALIDATOR_H_
