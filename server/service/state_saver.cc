#include "server/service/state_saver.h"

#include <algorithm>
#include <memory>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/service/service_log.h"

namespace smoke::service {

StateSaver::RestoreResult StateSaver::RestoreAll(const std::atomic<bool>* stop) {
  RestoreResult result;
  StateStore::Loaded loaded = store_->LoadAll(stop);
  for (const std::string& problem : loaded.problems) {
    // File names come from the directory: escaped, like anything not the server's own.
    LogEvent(absl::StrCat("state: skipped ", LogSafe(problem, 1024)));
    ++result.skipped;
  }
  for (const smoke::v1::RoomStateFile& saved : loaded.rooms) {
    if (stop != nullptr && stop->load()) break;
    absl::StatusOr<std::shared_ptr<Room>> room = rooms_->Restore(saved);
    const std::string path = store_->PathOf(saved.room_id());
    if (room.ok()) {
      ++result.restored;
      LogEvent(absl::StrCat("state: restored room ", LogSafe(saved.room_id()), " at step ",
                            saved.simulation().step(), saved.paused() ? " (paused)" : "",
                            " from \"", path, "\""));
      continue;
    }
    ++result.skipped;
    // A state that does not fit its scenario is as corrupt as a bad checksum; a room that
    // cannot run here now (backend, limits) may run after the next start.
    const bool corrupt = absl::IsInvalidArgument(room.status());
    std::string line = absl::StrCat("state: skipped room ", saved.room_id(), " from \"", path,
                                    "\": ", room.status().ToString());
    if (corrupt) {
      absl::Status moved = store_->MoveAside(path);
      absl::StrAppend(&line, moved.ok() ? absl::StrCat("; moved aside to \"", path, ".corrupt\"")
                                        : absl::StrCat("; ", moved.message()));
    } else {
      absl::StrAppend(&line, "; the file is kept");
    }
    LogEvent(LogSafe(line, 1024));
  }
  return result;
}

void StateSaver::Start() {
  absl::MutexLock lock(&mu_);
  if (started_ || stop_) return;
  started_ = true;
  thread_ = std::thread([this] { Loop(); });
}

void StateSaver::Stop() {
  {
    absl::MutexLock lock(&mu_);
    stop_ = true;
  }
  if (thread_.joinable()) thread_.join();
}

bool StateSaver::AwaitPeriod() {
  absl::MutexLock lock(&mu_);
  const absl::Time deadline = clock_->Now() + period_;
  while (!stop_ && clock_->Now() < deadline) {
    clock_->AwaitWithDeadline(&mu_, absl::Condition(&stop_), deadline);
  }
  return !stop_;
}

void StateSaver::Loop() {
  while (AwaitPeriod()) (void)SaveAll();  // errors are logged
}

absl::Status StateSaver::SaveAll() {
  absl::Status first;
  for (const std::shared_ptr<Room>& room : rooms_->List()) {
    smoke::v1::RoomStateFile state;
    absl::Duration held;
    absl::Status status = room->Snapshot(&state, &held);  // under the room's lock
    if (status.ok()) {
      absl::MutexLock lock(&save_mu_);
      // Deleted since List(): its file is gone (or about to go) and must stay gone.
      absl::StatusOr<std::shared_ptr<Room>> current = rooms_->Find(room->id());
      if (!current.ok() || *current != room) continue;
      const absl::Time start = clock_->Now();
      status = store_->Save(state);
      if (status.ok()) {
        ++saves_;
        longest_snapshot_ = std::max(longest_snapshot_, held);
        longest_write_ = std::max(longest_write_, clock_->Now() - start);
      }
    }
    if (!status.ok()) {
      LogEvent(absl::StrCat("state: cannot save room ", room->id(), ": ", status.ToString()));
      if (first.ok()) first = status;
    }
  }
  return first;
}

void StateSaver::Forget(const std::string& room_id) {
  absl::MutexLock lock(&save_mu_);
  if (absl::Status s = store_->Remove(room_id); !s.ok()) {
    LogEvent(absl::StrCat("state: cannot remove room ", room_id, ": ", s.ToString()));
  }
}

uint64_t StateSaver::saves() const {
  absl::MutexLock lock(&save_mu_);
  return saves_;
}

std::string StateSaver::Summary() const {
  absl::MutexLock lock(&save_mu_);
  return absl::StrCat(saves_, " room saves, longest snapshot under a room's lock ",
                      absl::FormatDuration(longest_snapshot_), ", longest serialise + write ",
                      absl::FormatDuration(longest_write_));
}

}  // namespace smoke::service
