#include "server/service/room_scheduler.h"

#include <algorithm>
#include <utility>

#include "absl/time/time.h"

namespace smoke::service {

RoomScheduler::RoomScheduler(int threads, Clock* clock) : clock_(clock) {
  for (int i = 0; i < std::max(1, threads); ++i) threads_.emplace_back([this] { Run(); });
}

RoomScheduler::~RoomScheduler() { Stop(); }

void RoomScheduler::Wake(std::weak_ptr<Room> room, uint64_t seq, absl::Time due) {
  absl::MutexLock lock(&mu_);
  if (stop_) return;
  queue_.push(Entry{due, seq, std::move(room)});
  ++pushes_;
}

void RoomScheduler::Stop() {
  {
    absl::MutexLock lock(&mu_);
    if (stop_ && threads_.empty()) return;
    stop_ = true;
  }
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
  absl::MutexLock lock(&mu_);
  while (!queue_.empty()) queue_.pop();
}

bool RoomScheduler::AwaitDueLocked() {
  while (true) {
    if (stop_) return false;
    const uint64_t seen = pushes_;
    auto changed = [this, seen]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
      return stop_ || pushes_ != seen;
    };
    const absl::Time now = clock_->Now();
    absl::Time wake = now + absl::Seconds(1);
    if (!queue_.empty()) {
      if (queue_.top().due <= now) return true;
      wake = std::min(wake, queue_.top().due);
    }
    clock_->AwaitWithDeadline(&mu_, absl::Condition(&changed), wake);
  }
}

void RoomScheduler::Run() {
  while (true) {
    Entry entry;
    {
      absl::MutexLock lock(&mu_);
      if (!AwaitDueLocked()) return;
      entry = queue_.top();
      queue_.pop();
    }
    if (std::shared_ptr<Room> room = entry.room.lock()) {
      if (std::optional<Room::Wake> next = room->Tick(entry.seq)) {
        Wake(room, next->seq, next->due);
      }
    }
  }
}

}  // namespace smoke::service
