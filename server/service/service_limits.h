// ServiceLimits: what one smoke-server accepts, from its flags (smoke_server_main.cc). Requests
// over a limit get RESOURCE_EXHAUSTED naming the limit.
#ifndef SMOKE_SERVER_SERVICE_SERVICE_LIMITS_H_
#define SMOKE_SERVER_SERVICE_SERVICE_LIMITS_H_

#include <cstdint>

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
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_SERVICE_LIMITS_H_
