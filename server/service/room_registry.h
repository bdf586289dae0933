// RoomRegistry: the server's rooms by id, and the server-wide limits on rooms, cells and
// particles (ServiceLimits). Creating a room reserves its share of the limits first, builds the
// simulation outside the lock, then publishes the room, so a slow backend start never blocks
// other calls.
//
// Thread-safety: thread-safe.
#ifndef SMOKE_SERVER_SERVICE_ROOM_REGISTRY_H_
#define SMOKE_SERVER_SERVICE_ROOM_REGISTRY_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_set.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "server/service/room.h"
#include "server/service/room_scheduler.h"
#include "server/service/service_limits.h"

namespace smoke::service {

class RoomRegistry {
 public:
  RoomRegistry(const ServiceLimits& limits, const RoomSimulationOptions& sim_options,
               RoomScheduler* scheduler, ServerMetrics* metrics)
      : limits_(limits), sim_options_(sim_options), scheduler_(scheduler), metrics_(metrics) {}

  // `scenario` is validated (ScenarioFromRequest). AlreadyExists for an id in use (or being
  // created), ResourceExhausted over a server-wide limit, and the errors of Room::Create.
  absl::StatusOr<std::shared_ptr<Room>> Create(const std::string& id,
                                               const smoke::v1::Scenario& scenario,
                                               const RoomClockOptions& clock)
      ABSL_LOCKS_EXCLUDED(mu_);
  // Brings back a room saved by Room::Snapshot (smoke-server --state-dir) under its saved id,
  // checked as CreateRoom checks a request (InvalidArgument naming the field, ResourceExhausted
  // over a limit), and with the errors of Create and Room::Restore.
  absl::StatusOr<std::shared_ptr<Room>> Restore(const smoke::v1::RoomStateFile& saved)
      ABSL_LOCKS_EXCLUDED(mu_);
  // Called with the id of every room Delete removes, after it is closed (the state store drops
  // its file). Set before the registry is shared.
  void SetOnDelete(std::function<void(const std::string&)> on_delete) {
    on_delete_ = std::move(on_delete);
  }
  // NotFound "room_id: no room \"<id>\"".
  absl::StatusOr<std::shared_ptr<Room>> Find(absl::string_view id) const ABSL_LOCKS_EXCLUDED(mu_);
  // Removes the room and closes its streams with NotFound. NotFound for an unknown id.
  absl::Status Delete(absl::string_view id) ABSL_LOCKS_EXCLUDED(mu_);
  // Every room, ordered by id.
  std::vector<std::shared_ptr<Room>> List() const ABSL_LOCKS_EXCLUDED(mu_);
  // Closes every room's streams with `status` (shutdown); the rooms stay listed.
  void CloseAll(const absl::Status& status) ABSL_LOCKS_EXCLUDED(mu_);
  int64_t size() const ABSL_LOCKS_EXCLUDED(mu_);

  const ServiceLimits& limits() const { return limits_; }

 private:
  // Reserves the limits for room `id`, builds it with `build` outside the lock, publishes and
  // starts it.
  absl::StatusOr<std::shared_ptr<Room>> Add(
      const std::string& id, const smoke::v1::Scenario& scenario,
      const std::function<absl::StatusOr<std::shared_ptr<Room>>()>& build)
      ABSL_LOCKS_EXCLUDED(mu_);

  const ServiceLimits limits_;
  const RoomSimulationOptions sim_options_;
  RoomScheduler* const scheduler_;
  ServerMetrics* const metrics_;
  std::function<void(const std::string&)> on_delete_;

  mutable absl::Mutex mu_;
  std::map<std::string, std::shared_ptr<Room>, std::less<>> rooms_ ABSL_GUARDED_BY(mu_);
  absl::flat_hash_set<std::string> pending_ ABSL_GUARDED_BY(mu_);
  int64_t cells_ ABSL_GUARDED_BY(mu_) = 0;  // reserved, rooms and pending ones
  int64_t particles_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_ROOM_REGISTRY_H_
