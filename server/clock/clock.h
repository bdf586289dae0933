// Clock: the one source of time for the components that wait or stamp durations (Room,
// RoomScheduler, StateSaver, ScenarioPlayer). They take a `Clock*` through their options or
// constructor, defaulting to RealClock(); tests hand them a FakeClock
// (tests/support/fake_clock.h) and move time by hand instead of sleeping.
//
//   Clock* clock = options.clock;                     // RealClock() unless a test set one
//   const absl::Time deadline = clock->Now() + period;
//   absl::MutexLock lock(&mu_);
//   while (!stop_ && clock->Now() < deadline) {
//     clock->AwaitWithDeadline(&mu_, absl::Condition(&stop_), deadline);
//   }
//
// Time points are monotonic: absl::Time values on the clock's own epoch (RealClock: the
// steady clock's), comparable and subtractable only with points of the same clock. They are
// not wall-clock (Unix) times; stamps meant for people or files (a frame's unix time, a state
// file's save time) stay absl::Now().
//
// Thread-safety: every method may be called from any thread at any time.
#ifndef SMOKE_SERVER_CLOCK_CLOCK_H_
#define SMOKE_SERVER_CLOCK_CLOCK_H_

#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace smoke {

class Clock {
 public:
  virtual ~Clock() = default;

  // Now, on the clock's monotonic time line: never decreases.
  virtual absl::Time Now() = 0;

  // Blocks until Now() >= deadline. Returns at once when the deadline has passed.
  virtual void SleepUntil(absl::Time deadline) = 0;

  // absl::Mutex::AwaitWithDeadline on this clock: `mu` is held on entry and on return; waits
  // (releasing `mu`) until `condition` holds or Now() >= deadline. Returns whether `condition`
  // held on return. Like absl's, it may return early with `condition` false: callers loop on
  // their own predicate and deadline.
  virtual bool AwaitWithDeadline(absl::Mutex* mu, const absl::Condition& condition,
                                 absl::Time deadline) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu) = 0;

  void SleepFor(absl::Duration duration) { SleepUntil(Now() + duration); }
};

// std::chrono::steady_clock and Abseil's real waits. A process-wide singleton, never
// destroyed; the default of every `Clock*` option.
Clock* RealClock();

}  // namespace smoke

#endif  // SMOKE_SERVER_CLOCK_CLOCK_H_
