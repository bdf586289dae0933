// LogEvent: one line on stderr per significant server event (room created, client subscribed,
// server shutting down), prefixed with the UTC time: "2026-12-14T09:30:00.123Z smoke-server: ...".
// Thread-safe: lines from different threads never interleave. SetLogQuiet(true) silences it (tests).
//
// What a caller sent is never logged as it came: LogSafe escapes it (no newline or control byte
// can forge a line) and cuts it short, and a request is logged by its fields only after they
// are validated. Lines an anonymous caller can cause at will (failed authentication) go through
// a LogRateLimiter.
#ifndef SMOKE_SERVER_SERVICE_SERVICE_LOG_H_
#define SMOKE_SERVER_SERVICE_SERVICE_LOG_H_

#include <cstdint>
#include <optional>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "server/clock/clock.h"

namespace smoke::service {

void LogEvent(absl::string_view line);
void SetLogQuiet(bool quiet);

// `text` for a log line: its first `max_bytes` bytes C-escaped (absl::CHexEscape: "\n" for a
// newline, "\x01" for a control byte, "\"" for a quote), then, when it was longer,
// "...(N bytes)". The result is printable ASCII.
std::string LogSafe(absl::string_view text, size_t max_bytes = 64);

// At most `burst` lines per `window` on `clock` (borrowed; must outlive it): a fixed window, so
// a flood costs at most `burst` lines a window. Thread-safe.
class LogRateLimiter {
 public:
  LogRateLimiter(int burst, absl::Duration window, Clock* clock = RealClock())
      : burst_(burst), window_(window), clock_(clock) {}

  // Whether a line may be logged now: nullopt when not (it is counted), else how many lines
  // were refused since the last one allowed (to be said in it).
  std::optional<uint64_t> Allow() ABSL_LOCKS_EXCLUDED(mu_);
  // LogEvent(line) when allowed, with "(N similar lines suppressed)" after it when N > 0.
  void Log(absl::string_view line) ABSL_LOCKS_EXCLUDED(mu_);

 private:
  const int burst_;
  const absl::Duration window_;
  Clock* const clock_;
  absl::Mutex mu_;
  absl::Time window_start_ ABSL_GUARDED_BY(mu_) = absl::InfinitePast();
  int in_window_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t suppressed_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_SERVICE_LOG_H_
