// ServiceLimits: what one smoke-server accepts, from its flags (smoke_server_main.cc). Requests
// over a limit get RESOURCE_EXHAUSTED naming the limit.
#ifndef SMOKE_SERVER_SERVICE_SERVICE_LIMITS_H_
#define SMOKE_SERVER_SERVICE_SERVICE_LIMITS_H_

#include <cstdint>

#include "server/scenario/scenario_validator.h"

namespace smoke::service {

struct ServiceLimits {
  int max_rooms = 64;
  int64_t max_cells_per_room = 2'000'000;  // interior grid cells
  int64_t max_particles_per_room = 1'000'000;  // a room's particle budget
  int64_t max_total_cells = 16'000'000;  // over all rooms
  int64_t max_total_particles = 32'000'000;  // sum of the rooms' particle budgets
  int max_subscribers = 1000;  // open Subscribe streams on the server
  int max_subscribers_per_room = 500;
  double max_time_scale = 100.0;
  int subscriber_queue_frames = 8;  // latest-wins queue depth per subscriber
  // The most entries of a CreateRoom scenario (proto/smoke/v1/scenario.proto documents each
  // beside its field); the defaults are scenario::ScenarioLimits'. Names and tables have fixed
  // limits (scenario_validator.h).
  int max_fires_per_room = scenario::ScenarioLimits::kDefaultMaxFires;
  int max_events_per_room = scenario::ScenarioLimits::kDefaultMaxEvents;
  int max_probes_per_room = scenario::ScenarioLimits::kDefaultMaxProbes;
  int max_openings_per_room = scenario::ScenarioLimits::kDefaultMaxOpenings;
  int max_obstacles_per_room = scenario::ScenarioLimits::kDefaultMaxObstacles;
  // The largest request message, in bytes (gRPC's default, 4 MiB); a bigger one gets
  // RESOURCE_EXHAUSTED from gRPC before it is parsed. Raise it for meshes sent in
  // CreateRoom.room.mesh.data.
  int max_request_bytes = 4 << 20;
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_SERVICE_LIMITS_H_
