#include "server/service/service_log.h"

#include <atomic>
#include <cstdio>
#include <string>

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

}  // namespace smoke::service
