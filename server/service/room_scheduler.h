// RoomScheduler: a small pool of threads that step every room on its own clock. Each room has
// at most one live wake-up (Room::Tick's sequence number makes older ones stale); the threads
// sleep until the earliest one is due, so a paused room, which arms none, costs nothing.
// GPU rooms share the GPU through RoomSimulation's single GPU thread.
//
// Time comes from `clock` (RealClock() by default; borrowed, must outlive the scheduler): due
// times are points on it, and the rooms read the same clock (Room takes it from clock()), so a
// test's FakeClock drives every room's steps.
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
#include "absl/time/time.h"
#include "server/clock/clock.h"
#include "server/service/room.h"

namespace smoke::service {

class RoomScheduler {
 public:
  explicit RoomScheduler(int threads, Clock* clock = RealClock());
  ~RoomScheduler();
  RoomScheduler(const RoomScheduler&) = delete;
  RoomScheduler& operator=(const RoomScheduler&) = delete;

  // Runs room->Tick(seq) at `due` on clock() (or as soon as a thread is free after it).
  void Wake(std::weak_ptr<Room> room, uint64_t seq, absl::Time due) ABSL_LOCKS_EXCLUDED(mu_);
  void Stop() ABSL_LOCKS_EXCLUDED(mu_);

  Clock* clock() const { return clock_; }

 private:
  struct Entry {
    absl::Time due;
    uint64_t seq;
    std::weak_ptr<Room> room;
    bool operator>(const Entry& other) const { return due > other.due; }
  };
  void Run() ABSL_LOCKS_EXCLUDED(mu_);
  // Waits until the earliest entry is due (true) or Stop() (false).
  bool AwaitDueLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  Clock* const clock_;
  absl::Mutex mu_;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue_ ABSL_GUARDED_BY(mu_);
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  uint64_t pushes_ ABSL_GUARDED_BY(mu_) = 0;  // wakes the threads when an earlier entry arrives
  std::vector<std::thread> threads_;
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_ROOM_SCHEDULER_H_
