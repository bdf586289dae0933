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
// Sizes (ScenarioLimits below): every name, count and table of a scenario is bounded, so that
// nothing in a scenario can make a frame, a status or a list of rooms grow without bound, and
// the checks run in time linear in the scenario's size (names are looked up in hash tables, and
// the cells the obstacles cover are counted before CellMap::Build fills them). A size over its
// limit is InvalidArgument naming the field ("probes: at most 1024 probes, got 40000");
// smoke-server checks the counts it lets an operator raise first, as ResourceExhausted naming
// the flag (request_validation.h), and passes its limits in.
//
// Cost: linear in the scenario's size plus one CellMap of the room (as large as the room's grid,
// at most kMaxInteriorCells padded cells), which it then discards.
//
// Thread-safety: stateless; safe to call concurrently.
#ifndef SMOKE_SERVER_SCENARIO_SCENARIO_VALIDATOR_H_
#define SMOKE_SERVER_SCENARIO_SCENARIO_VALIDATOR_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::scenario {

// The longest name of a scenario, room, fire, opening, probe or space, in bytes (a space's name
// also keeps to [A-Za-z0-9_-]: it names CSV columns). Events and controls refer to names, and
// frames, statuses and CSV headers carry them.
inline constexpr int kMaxNameBytes = 64;
// The longest scenario description, in bytes.
inline constexpr int kMaxDescriptionBytes = 16 * 1024;
// The most points in one fire's hrr.table.
inline constexpr int kMaxHrrTablePoints = 10'000;
// How much of the grid the obstacles may fill together, in multiples of the room's interior
// cells (obstacles may overlap; a mesh's boxes never do): CellMap::Build's cost is the cells
// the obstacles cover, so this keeps it linear in the grid.
inline constexpr int kMaxObstacleCoverage = 4;

// The counts a scenario may hold. The defaults are the limits for scenario files; smoke-server
// passes its own (its --max_*_per_room flags, docs/server.md).
struct ScenarioLimits {
  static constexpr int kDefaultMaxFires = 256;
  static constexpr int kDefaultMaxEvents = 10'000;
  static constexpr int kDefaultMaxProbes = 1024;
  static constexpr int kDefaultMaxOpenings = 1024;
  // As many boxes as a mesh import may write (mesh_import.h kMaxMeshBoxes).
  static constexpr int kDefaultMaxObstacles = 1'000'000;

  int max_fires = kDefaultMaxFires;
  int max_events = kDefaultMaxEvents;
  int max_probes = kDefaultMaxProbes;
  int max_openings = kDefaultMaxOpenings;
  int max_obstacles = kDefaultMaxObstacles;
};

// Returns OK when `scenario` satisfies every rule in proto/smoke/v1/scenario.proto and
// scenarios/README.md and keeps within `limits`; otherwise InvalidArgument describing the first
// violation.
absl::Status ValidateScenario(const smoke::v1::Scenario& scenario,
                              const ScenarioLimits& limits = {});

// What a valid scenario may not mean: each a field path and what is odd about it, in the form
// of an error ("room.spaces[2]: ..."), none of them a reason to refuse the scenario. Today:
// a space of a building with fires that no fire burns in and nothing joins, directly or through
// other spaces, to a space with a fire (neither an internal opening, open or closed since an
// event may open it, nor free cells that touch), so no smoke ever reaches it. Precondition: ValidateScenario(scenario) is OK (it
// builds the same cell map). Thread-safe.
std::vector<std::string> ScenarioWarnings(const smoke::v1::Scenario& scenario);

}  // namespace smoke::scenario

#endif  // SMOKE_SERVER_SCENARIO_SCENARIO_VALIDATOR_H_
