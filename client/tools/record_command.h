// smoke-client record: writes one room's frame stream to a recording file
// (client/frame_recording.h, format in docs/client.md) until --duration_s of wall time, --frames
// frames, Ctrl-C, or a permanent error. The room's RoomInfo (GetRoom) goes into the header, so a
// replay knows the room's size. Reconnects as FrameSubscription; frames keep their receive
// times, so a gap in the file shows a drop.
//
// Errors: GetRoom's and the subscription's permanent errors; the writer's file errors. The file
// is closed (complete and readable) on every return after it was created.
// Thread-safety: RunRecord blocks the calling thread; `interrupted` may be set from a signal.
#ifndef SMOKE_CLIENT_TOOLS_RECORD_COMMAND_H_
#define SMOKE_CLIENT_TOOLS_RECORD_COMMAND_H_

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "client/connection.h"
#include "client/reconnect_backoff.h"
#include "smoke/v1/service.pb.h"

namespace smoke::client {

struct RecordOptions {
  smoke::v1::SubscribeRequest request;
  ReconnectPolicy reconnect;
  std::string out_path;
  absl::Duration duration = absl::ZeroDuration();  // zero: no limit
  uint64_t frames = 0;  // 0: no limit
};

absl::Status RunRecord(const Connection& connection, const RecordOptions& options,
                       const std::atomic<bool>& interrupted, std::FILE* out);

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_TOOLS_RECORD_COMMAND_H_
