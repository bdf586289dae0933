#include "server/service/room_registry.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "server/service/request_validation.h"

namespace smoke::service {

absl::StatusOr<std::shared_ptr<Room>> RoomRegistry::Create(const std::string& id,
                                                           const smoke::v1::Scenario& scenario,
                                                           const RoomClockOptions& clock) {
  return Add(id, scenario, [&] {
    return Room::Create(id, scenario, clock, sim_options_, scheduler_, metrics_);
  });
}

absl::StatusOr<std::shared_ptr<Room>> RoomRegistry::Restore(
    const smoke::v1::RoomStateFile& saved) {
  if (absl::Status s = ValidateRoomId(saved.room_id()); !s.ok()) return s;
  if (absl::Status s = ValidateTimeScale("time_scale", saved.time_scale(), limits_.max_time_scale);
      !s.ok()) {
    return s;
  }
  smoke::v1::CreateRoomRequest request;
  request.set_room_id(saved.room_id());
  *request.mutable_scenario() = saved.scenario();
  absl::StatusOr<smoke::v1::Scenario> scenario = ScenarioFromRequest(request, limits_);
  if (!scenario.ok()) return scenario.status();
  return Add(saved.room_id(), saved.scenario(), [&] {
    return Room::Restore(saved, sim_options_, scheduler_, metrics_);
  });
}

absl::StatusOr<std::shared_ptr<Room>> RoomRegistry::Add(
    const std::string& id, const smoke::v1::Scenario& scenario,
    const std::function<absl::StatusOr<std::shared_ptr<Room>>()>& build) {
  const int64_t cells = RoomSimulation::CellsOf(scenario.room());
  const int64_t particles = scenario.settings().particle_budget();
  {
    absl::MutexLock lock(&mu_);
    if (rooms_.contains(id) || pending_.contains(id)) {
      return absl::AlreadyExistsError(absl::StrCat("room_id: room \"", id, "\" already exists"));
    }
    const int64_t rooms = static_cast<int64_t>(rooms_.size() + pending_.size());
    if (rooms >= limits_.max_rooms) {
      return absl::ResourceExhaustedError(absl::StrCat(
          "room_id: the server holds its limit of ", limits_.max_rooms, " rooms (--max_rooms)"));
    }
    if (cells_ + cells > limits_.max_total_cells) {
      return absl::ResourceExhaustedError(
          absl::StrCat("room: ", cells, " more grid cells would exceed the server's limit of ",
                       limits_.max_total_cells, " (--max_total_cells; ", cells_, " in use)"));
    }
    if (particles_ + particles > limits_.max_total_particles) {
      return absl::ResourceExhaustedError(absl::StrCat(
          "settings.particle_budget: ", particles,
          " more particles would exceed the server's limit of ", limits_.max_total_particles,
          " (--max_total_particles; ", particles_, " in use)"));
    }
    pending_.insert(id);
    cells_ += cells;
    particles_ += particles;
  }
  absl::StatusOr<std::shared_ptr<Room>> room = build();
  absl::MutexLock lock(&mu_);
  pending_.erase(id);
  if (!room.ok()) {
    cells_ -= cells;
    particles_ -= particles;
    return room.status();
  }
  rooms_.emplace(id, *room);
  (*room)->Start();
  return room;
}

absl::StatusOr<std::shared_ptr<Room>> RoomRegistry::Find(absl::string_view id) const {
  absl::MutexLock lock(&mu_);
  auto it = rooms_.find(id);
  if (it == rooms_.end()) {
    return absl::NotFoundError(absl::StrCat("room_id: no room \"", id, "\""));
  }
  return it->second;
}

absl::Status RoomRegistry::Delete(absl::string_view id) {
  std::shared_ptr<Room> room;
  {
    absl::MutexLock lock(&mu_);
    auto it = rooms_.find(id);
    if (it == rooms_.end()) {
      return absl::NotFoundError(absl::StrCat("room_id: no room \"", id, "\""));
    }
    room = std::move(it->second);
    rooms_.erase(it);
    cells_ -= room->cells();
    particles_ -= room->particle_budget();
  }
  room->Close(absl::NotFoundError(absl::StrCat("room \"", id, "\" was deleted")));
  if (on_delete_) on_delete_(std::string(id));
  return absl::OkStatus();
}

std::vector<std::shared_ptr<Room>> RoomRegistry::List() const {
  absl::MutexLock lock(&mu_);
  std::vector<std::shared_ptr<Room>> rooms;
  rooms.reserve(rooms_.size());
  for (const auto& [id, room] : rooms_) rooms.push_back(room);
  return rooms;
}

void RoomRegistry::CloseAll(const absl::Status& status) {
  for (const std::shared_ptr<Room>& room : List()) room->Close(status);
}

int64_t RoomRegistry::size() const {
  absl::MutexLock lock(&mu_);
  return static_cast<int64_t>(rooms_.size());
}

}  // namespace smoke::service
