// smoke-client watch: a live view of one room's stream: a terminal table redrawn about once a
// second (frames/s, kbit/s, simulated time, layer height, particles, every probe's visibility,
// soot and further readings, reconnects, connection state), or one plain line per refresh when
// the output is not a terminal. Runs a RoomReplica (client/room_replica.h).
//
// Errors: the replica's permanent errors (NOT_FOUND room, PERMISSION_DENIED, UNAUTHENTICATED,
// INVALID_ARGUMENT request) or the last error after the reconnect attempts ran out.
// Thread-safety: RunWatch blocks the calling thread; `interrupted` may be set from a signal.
#ifndef SMOKE_CLIENT_TOOLS_WATCH_COMMAND_H_
#define SMOKE_CLIENT_TOOLS_WATCH_COMMAND_H_

#include <atomic>
#include <cstdio>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "client/connection.h"
#include "client/reconnect_backoff.h"
#include "smoke/v1/service.pb.h"

namespace smoke::client {

struct WatchOptions {
  smoke::v1::SubscribeRequest request;
  ReconnectPolicy reconnect;
  absl::Duration duration = absl::ZeroDuration();  // wall time; zero: until interrupted
  absl::Duration refresh = absl::Seconds(1);
  bool terminal = false;  // redraw a table in place (ANSI) instead of appending lines
};

absl::Status RunWatch(const Connection& connection, const WatchOptions& options,
                      const std::atomic<bool>& interrupted, std::FILE* out);

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_TOOLS_WATCH_COMMAND_H_
