// RoomScheduler: a small pool of threads that step every room on its own clock. Each room has
// at most one live wake-up (Room::Tick's sequence number makes older ones stale); the threads
// sleep until the earliest one is due, so a paused room, which arms none, costs nothing.
// GPU rooms share the GPU through RoomSimulation's single GPU thread.
//
// Thread-safety: thread-safe. Stop() (or the destructor) joins the threads; wake-ups after it
// are dropped.
#ifndef SMOKE_SERVER_SERVICE_ROOM_SCHEDULER_H_
#define SMOKE_SERVER_SERVICE_ROOM_SCHEDULER_H_

#include <cstdint>
#include <memory>
#include <queue>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "server/service/room.h"

namespace smoke::service {

class RoomScheduler {
 public:
  explicit RoomScheduler(int threads);
  ~RoomScheduler();
  RoomScheduler(const RoomScheduler&) = delete;
  RoomScheduler& operator=(const RoomScheduler&) = delete;

  // Runs room->Tick(seq) at `due` (or as soon as a thread is free after it).
  void Wake(std::weak_ptr<Room> room, uint64_t seq, SteadyClock::time_point due)
      ABSL_LOCKS_EXCLUDED(mu_);
  void Stop() ABSL_LOCKS_EXCLUDED(mu_);

 private:
  struct Entry {
    SteadyClock::time_point due;
    uint64_t seq;
    std::weak_ptr<Room> room;
    bool operator>(const Entry& other) const { return due > other.due; }
  };
  void Run() ABSL_LOCKS_EXCLUDED(mu_);

  absl::Mutex mu_;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue_ ABSL_GUARDED_BY(mu_);
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  uint64_t pushes_ ABSL_GUARDED_BY(mu_) = 0;  // wakes the threads when an earlier entry arrives
  std::vector<std::thread> threads_;
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_ROOM_SCHEDULER_H_
