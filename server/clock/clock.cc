#include "server/clock/clock.h"

#include <chrono>

#include "absl/time/clock.h"

namespace smoke {
namespace {

class SteadyClock final : public Clock {
 public:
  absl::Time Now() override {
    return absl::UnixEpoch() +
           absl::FromChrono(std::chrono::steady_clock::now().time_since_epoch());
  }

  void SleepUntil(absl::Time deadline) override {
    const absl::Duration left = deadline - Now();
    if (left > absl::ZeroDuration()) absl::SleepFor(left);
  }

  bool AwaitWithDeadline(absl::Mutex* mu, const absl::Condition& condition, absl::Time deadline)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu) override {
    // Abseil's deadlines are wall-clock times; a steady timeout does not jump with the wall.
    return mu->AwaitWithTimeout(condition, deadline - Now());
  }
};

}  // namespace

Clock* RealClock() {
  static Clock* const clock = new SteadyClock();
  return clock;
}

}  // namespace smoke
