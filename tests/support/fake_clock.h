// FakeClock: a Clock (server/clock/clock.h) whose time moves only when a test calls Advance, so
// that what a component does at a time can be checked without sleeping and without bounds that
// depend on the machine's speed.
//
//   testing::FakeClock clock;
//   options.clock = &clock;
//   ...
//   clock.Advance(absl::Milliseconds(50));   // a room due in 50 ms steps now, however slow the
//                                            // machine; the test then waits for the effect
//
// SleepUntil returns once Advance has reached the deadline. AwaitWithDeadline returns when the
// condition holds or Advance has reached the deadline; it re-checks both at least every
// millisecond of real time (an Advance does not touch the waiter's mutex, so Abseil would not
// re-evaluate the condition on its own), which costs a little CPU and never decides an outcome.
//
// Thread-safety: thread-safe; Advance may run on any thread while others wait.
#ifndef SMOKE_TESTS_SUPPORT_FAKE_CLOCK_H_
#define SMOKE_TESTS_SUPPORT_FAKE_CLOCK_H_

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "server/clock/clock.h"

namespace smoke::testing {

class FakeClock final : public Clock {
 public:
  // Starts at an arbitrary fixed point, far from the epoch so that "now - 1 h" is still valid.
  explicit FakeClock(absl::Time start = absl::UnixEpoch() + absl::Hours(24)) : now_(start) {}

  absl::Time Now() ABSL_LOCKS_EXCLUDED(mu_) override {
    absl::MutexLock lock(&mu_);
    return now_;
  }

  // Moves time forward by `duration` (>= 0) and wakes every waiter whose deadline it reaches.
  void Advance(absl::Duration duration) ABSL_LOCKS_EXCLUDED(mu_) {
    absl::MutexLock lock(&mu_);
    if (duration > absl::ZeroDuration()) now_ += duration;
  }

  void SleepUntil(absl::Time deadline) ABSL_LOCKS_EXCLUDED(mu_) override {
    absl::MutexLock lock(&mu_);
    ++waiters_;
    auto reached = [this, deadline]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
      return now_ >= deadline;
    };
    mu_.Await(absl::Condition(&reached));
    --waiters_;
  }

  bool AwaitWithDeadline(absl::Mutex* mu, const absl::Condition& condition, absl::Time deadline)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu) override {
    AddWaiter(+1);
    bool held = condition.Eval();
    while (!held && Now() < deadline) {
      mu->AwaitWithTimeout(condition, absl::Milliseconds(1));
      held = condition.Eval();
    }
    AddWaiter(-1);
    return held;
  }

  // Threads blocked in SleepUntil or AwaitWithDeadline now.
  int waiters() ABSL_LOCKS_EXCLUDED(mu_) {
    absl::MutexLock lock(&mu_);
    return waiters_;
  }

  // Blocks (in real time, up to `timeout`) until at least `n` threads wait on this clock: a
  // component that computes its deadline when it starts waiting (a period from now) has then
  // done so, and the next Advance counts for it. Returns whether they were there.
  bool AwaitWaiters(int n, absl::Duration timeout = absl::Seconds(20)) ABSL_LOCKS_EXCLUDED(mu_) {
    absl::MutexLock lock(&mu_);
    auto enough = [this, n]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) { return waiters_ >= n; };
    return mu_.AwaitWithTimeout(absl::Condition(&enough), timeout);
  }

 private:
  void AddWaiter(int delta) ABSL_LOCKS_EXCLUDED(mu_) {
    absl::MutexLock lock(&mu_);
    waiters_ += delta;
  }

  absl::Mutex mu_;
  absl::Time now_ ABSL_GUARDED_BY(mu_);
  int waiters_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace smoke::testing

#endif  // SMOKE_TESTS_SUPPORT_FAKE_CLOCK_H_
