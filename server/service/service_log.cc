#include "server/service/service_log.h"

#include <atomic>
#include <cstdio>
#include <string>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace smoke::service {
namespace {
std::atomic<bool> quiet{false};
}  // namespace

void SetLogQuiet(bool q) { quiet.store(q); }

void LogEvent(absl::string_view line) {
  if (quiet.load()) return;
  const std::string text =
      absl::StrCat(absl::FormatTime("%Y-%m-%dT%H:%M:%E3SZ", absl::Now(), absl::UTCTimeZone()),
                   " smoke-server: ", line, "\n");
  std::fwrite(text.data(), 1, text.size(), stderr);  // one write: lines do not interleave
}

std::string LogSafe(absl::string_view text, size_t max_bytes) {
  if (text.size() <= max_bytes) return absl::CHexEscape(text);
  return absl::StrCat(absl::CHexEscape(text.substr(0, max_bytes)), "...(", text.size(),
                      " bytes)");
}

std::optional<uint64_t> LogRateLimiter::Allow() {
  const absl::Time now = clock_->Now();
  absl::MutexLock lock(&mu_);
  if (now - window_start_ >= window_) {
    window_start_ = now;
    in_window_ = 0;
  }
  if (in_window_ >= burst_) {
    ++suppressed_;
    return std::nullopt;
  }
  ++in_window_;
  const uint64_t suppressed = suppressed_;
  suppressed_ = 0;
  return suppressed;
}

void LogRateLimiter::Log(absl::string_view line) {
  const std::optional<uint64_t> suppressed = Allow();
  if (!suppressed.has_value()) return;
  if (*suppressed == 0) {
    LogEvent(line);
  } else {
    LogEvent(absl::StrCat(line, " (", *suppressed, " similar lines suppressed)"));
  }
}

}  // namespace smoke::service
