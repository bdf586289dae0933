// ReconnectBackoff: the delays between a client's reconnection attempts: exponential, capped and
// jittered, so that a server restart is not met by every client at the same instant.
//
//   ReconnectPolicy policy;                       // 250 ms, x2, capped at 10 s, +-20 % jitter
//   absl::StatusOr<ReconnectBackoff> backoff = ReconnectBackoff::Create(policy, /*seed=*/42);
//   absl::Duration wait = backoff->Next();        // 200..300 ms, then 400..600 ms, ...
//   backoff->Reset();                             // after a stream that delivered frames
//
// Attempt n (0-based since the last Reset) waits min(max_backoff, initial_backoff * multiplier^n)
// scaled by a factor drawn uniformly from [1 - jitter, 1 + jitter] (then capped at max_backoff
// again). The jitter comes from a generator seeded by the caller, so a test can reproduce it.
//
// Errors: Create is InvalidArgument (naming the field) for a non-positive or infinite
// initial_backoff, a max_backoff below it, a multiplier below 1, a jitter outside [0, 1) or a
// negative max_attempts.
// Thread-safety: thread-compatible.
#ifndef SMOKE_CLIENT_RECONNECT_BACKOFF_H_
#define SMOKE_CLIENT_RECONNECT_BACKOFF_H_

#include <cstdint>
#include <random>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace smoke::client {

struct ReconnectPolicy {
  absl::Duration initial_backoff = absl::Milliseconds(250);  // before the first retry
  absl::Duration max_backoff = absl::Seconds(10);  // the cap on every wait
  double multiplier = 2.0;  // growth per failed attempt, >= 1
  double jitter = 0.2;  // relative spread of each wait, [0, 1)
  // Consecutive failed attempts before giving up (the last error is reported); 0: never give up.
  int max_attempts = 0;
  // How long one attempt waits for the TCP/TLS connection before it counts as failed.
  absl::Duration connect_timeout = absl::Seconds(5);
};

absl::Status ValidateReconnectPolicy(const ReconnectPolicy& policy);

class ReconnectBackoff {
 public:
  static absl::StatusOr<ReconnectBackoff> Create(const ReconnectPolicy& policy, uint64_t seed);

  // The wait before the next attempt; advances the attempt count.
  absl::Duration Next();
  // Back to the initial wait (a stream was established).
  void Reset() { attempt_ = 0; }
  // Waits handed out since the last Reset.
  int attempt() const { return attempt_; }

 private:
  ReconnectBackoff(const ReconnectPolicy& policy, uint64_t seed) : policy_(policy), rng_(seed) {}

  ReconnectPolicy policy_;
  std::mt19937_64 rng_;
  int attempt_ = 0;
};

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_RECONNECT_BACKOFF_H_
