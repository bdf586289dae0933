// LogEvent: one line on stderr per significant server event (room created, client subscribed,
// server shutting down), prefixed with the UTC time: "2026-12-14T09:30:00.123Z smoke-server: ...".
// Thread-safe: lines from different threads never interleave. SetLogQuiet(true) silences it (tests).
#ifndef SMOKE_SERVER_SERVICE_SERVICE_LOG_H_
#define SMOKE_SERVER_SERVICE_SERVICE_LOG_H_

#include "absl/strings/string_view.h"

namespace smoke::service {

void LogEvent(absl::string_view line);
void SetLogQuiet(bool quiet);

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_SERVICE_LOG_H_
