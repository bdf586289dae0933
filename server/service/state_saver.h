// StateSaver: smoke-server's persistence (--state_dir). At start-up it brings back every room
// saved in the StateStore (same ids, same simulation, same clock settings); while the server
// runs it saves every room every `period` on `clock` (RealClock() by default), and once more on
// graceful shutdown;
// when a room is deleted its file goes too.
//
//   StateSaver saver(store.get(), rooms.get(), absl::Seconds(1));
//   saver.RestoreAll();       // before the server takes calls
//   saver.Start();            // periodic saves on a thread of its own
//   ...
//   saver.Stop();             // at shutdown, after the scheduler stopped
//   saver.SaveAll();          // the final save
//
// A save copies the room's state under the room's lock (Room::Snapshot: the particles and a
// few hundred bytes more) and serialises and writes it outside, so a room's steps wait only for
// the copy. Files that cannot be read or whose state does not fit are reported on the log and
// moved aside as ".corrupt" (StateStore::LoadAll); rooms that cannot run here now (a backend
// that is unavailable, limits lowered) are reported and their files left for a later start.
//
// Thread-safety: thread-safe. Saves and removals are serialised, so a room deleted while it is
// being saved never leaves a file behind. `store`, `rooms` and `clock` are borrowed and must
// outlive it.
#ifndef SMOKE_SERVER_SERVICE_STATE_SAVER_H_
#define SMOKE_SERVER_SERVICE_STATE_SAVER_H_

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "server/clock/clock.h"
#include "server/service/room_registry.h"
#include "server/service/state_store.h"

namespace smoke::service {

class StateSaver {
 public:
  StateSaver(StateStore* store, RoomRegistry* rooms, absl::Duration period,
             Clock* clock = RealClock())
      : store_(store), rooms_(rooms), period_(period), clock_(clock) {}
  ~StateSaver() { Stop(); }
  StateSaver(const StateSaver&) = delete;
  StateSaver& operator=(const StateSaver&) = delete;

  struct RestoreResult {
    int restored = 0;
    int skipped = 0;  // reported on the log
  };
  // Restores every saved room into the registry; stops early once `*stop` (when given) is set
  // (a signal during start-up).
  RestoreResult RestoreAll(const std::atomic<bool>* stop = nullptr);
  // Starts the periodic saves (once).
  void Start() ABSL_LOCKS_EXCLUDED(mu_);
  // Stops them; waits for a save in progress. Idempotent.
  void Stop() ABSL_LOCKS_EXCLUDED(mu_);
  // Saves every room now. The first error (others are logged); rooms deleted meanwhile are
  // skipped.
  absl::Status SaveAll() ABSL_LOCKS_EXCLUDED(save_mu_);
  // The room was deleted: removes its file.
  void Forget(const std::string& room_id) ABSL_LOCKS_EXCLUDED(save_mu_);

  uint64_t saves() const ABSL_LOCKS_EXCLUDED(save_mu_);
  // "N room saves, longest snapshot under a room's lock T, longest serialise + write T".
  std::string Summary() const ABSL_LOCKS_EXCLUDED(save_mu_);

 private:
  void Loop() ABSL_LOCKS_EXCLUDED(mu_);
  // Waits one period on the clock; false once Stop() was called.
  bool AwaitPeriod() ABSL_LOCKS_EXCLUDED(mu_);

  StateStore* const store_;
  RoomRegistry* const rooms_;
  const absl::Duration period_;
  Clock* const clock_;

  absl::Mutex mu_;
  bool started_ ABSL_GUARDED_BY(mu_) = false;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  std::thread thread_;

  mutable absl::Mutex save_mu_;  // one save or removal at a time
  uint64_t saves_ ABSL_GUARDED_BY(save_mu_) = 0;
  absl::Duration longest_snapshot_ ABSL_GUARDED_BY(save_mu_);
  absl::Duration longest_write_ ABSL_GUARDED_BY(save_mu_);
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_STATE_SAVER_H_
