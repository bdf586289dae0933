#include "client/reconnect_backoff.h"

#include <algorithm>
#include <cmath>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace smoke::client {

absl::Status ValidateReconnectPolicy(const ReconnectPolicy& policy) {
  if (policy.initial_backoff <= absl::ZeroDuration() ||
      policy.initial_backoff == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError(
        absl::StrCat("reconnect.initial_backoff: must be finite and > 0, got ",
                     absl::FormatDuration(policy.initial_backoff)));
  }
  if (policy.max_backoff < policy.initial_backoff ||
      policy.max_backoff == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError(
        absl::StrCat("reconnect.max_backoff: must be finite and >= initial_backoff (",
                     absl::FormatDuration(policy.initial_backoff), "), got ",
                     absl::FormatDuration(policy.max_backoff)));
  }
  if (!(policy.multiplier >= 1.0) || !std::isfinite(policy.multiplier)) {
    return absl::InvalidArgumentError(
        absl::StrCat("reconnect.multiplier: must be finite and >= 1, got ", policy.multiplier));
  }
  if (!(policy.jitter >= 0.0 && policy.jitter < 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("reconnect.jitter: must be in [0, 1), got ", policy.jitter));
  }
  if (policy.max_attempts < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("reconnect.max_attempts: must be >= 0 (0: unlimited), got ",
                     policy.max_attempts));
  }
  if (policy.connect_timeout <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError(
        absl::StrCat("reconnect.connect_timeout: must be > 0, got ",
                     absl::FormatDuration(policy.connect_timeout)));
  }
  return absl::OkStatus();
}

absl::StatusOr<ReconnectBackoff> ReconnectBackoff::Create(const ReconnectPolicy& policy,
                                                          uint64_t seed) {
  if (absl::Status status = ValidateReconnectPolicy(policy); !status.ok()) return status;
  return ReconnectBackoff(policy, seed);
}

absl::Duration ReconnectBackoff::Next() {
  const double initial_s = absl::ToDoubleSeconds(policy_.initial_backoff);
  const double max_s = absl::ToDoubleSeconds(policy_.max_backoff);
  // Capped before the jitter so that a long outage does not overflow the power.
  const double base_s = std::min(max_s, initial_s * std::pow(policy_.multiplier, attempt_));
  std::uniform_real_distribution<double> spread(1.0 - policy_.jitter, 1.0 + policy_.jitter);
  const double wait_s = std::min(max_s, base_s * (policy_.jitter > 0.0 ? spread(rng_) : 1.0));
  if (attempt_ < 1000) ++attempt_;  // the cap holds long before; no overflow
  return absl::Seconds(wait_s);
}

}  // namespace smoke::client
