#include "client/tools/record_command.h"

#include <memory>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "client/frame_recording.h"
#include "client/frame_subscription.h"

namespace smoke::client {
namespace {

constexpr absl::Duration kPoll = absl::Milliseconds(50);

// What the network thread's callback shares with the command's thread.
struct RecordState {
  absl::Mutex mu;
  FrameRecordingWriter* writer ABSL_GUARDED_BY(mu) = nullptr;
  uint64_t frames ABSL_GUARDED_BY(mu) = 0;
  uint64_t limit ABSL_GUARDED_BY(mu) = 0;
  absl::Status error ABSL_GUARDED_BY(mu);
};

}  // namespace

absl::Status RunRecord(const Connection& connection, const RecordOptions& options,
                       const std::atomic<bool>& interrupted, std::FILE* out) {
  // The room's description first: an unknown room or a bad token fails before any file exists.
  smoke::v1::GetRoomRequest get;
  get.set_room_id(options.request.room_id());
  smoke::v1::RoomInfo info;
  if (grpc::Status got = connection.Stub()->GetRoom(connection.NewContext(absl::Seconds(10)).get(),
                                                     get, &info);
      !got.ok()) {
    return FromGrpcStatus(got, "GetRoom");
  }
  absl::StatusOr<std::unique_ptr<FrameRecordingWriter>> writer =
      FrameRecordingWriter::Create(options.out_path, info);
  if (!writer.ok()) return writer.status();

  RecordState state;
  {
    absl::MutexLock lock(&state.mu);
    state.writer = writer->get();
    state.limit = options.frames;
  }
  FrameSubscriptionOptions subscription_options;
  subscription_options.request = options.request;
  subscription_options.reconnect = options.reconnect;
  subscription_options.on_frame = [&state](const smoke::v1::SubscribeResponse& response,
                                           absl::Time received) {
    absl::MutexLock lock(&state.mu);
    if (!state.error.ok() || (state.limit > 0 && state.frames >= state.limit)) return;
    state.error = state.writer->Append(response.frame(), absl::ToUnixMicros(received),
                                       response.tick_time_unix_us());
    if (state.error.ok()) ++state.frames;
  };
  absl::StatusOr<std::unique_ptr<FrameSubscription>> subscription =
      FrameSubscription::Start(connection, std::move(subscription_options));
  if (!subscription.ok()) return subscription.status();

  const absl::Time start = absl::Now();
  const absl::Time end = options.duration > absl::ZeroDuration() ? start + options.duration
                                                                  : absl::InfiniteFuture();
  absl::Status status;
  while (!interrupted.load() && absl::Now() < end) {
    {
      absl::MutexLock lock(&state.mu);
      auto finished = [&state]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(state.mu) {
        return !state.error.ok() || (state.limit > 0 && state.frames >= state.limit);
      };
      if (state.mu.AwaitWithTimeout(absl::Condition(&finished), kPoll)) {
        status = state.error;
        break;
      }
    }
    if (absl::Status stopped = (*subscription)->Wait(absl::ZeroDuration());
        !absl::IsDeadlineExceeded(stopped)) {
      status = stopped;
      break;
    }
  }
  (*subscription)->Stop();
  const SubscriptionStats stats = (*subscription)->Stats();
  absl::Status closed = (*writer)->Close();
  if (status.ok()) status = closed;
  uint64_t frames = 0;
  {
    absl::MutexLock lock(&state.mu);
    frames = state.frames;
  }
  std::fprintf(out, "recorded %llu frames (%llu bytes) of room %s to %s in %.1f s, %llu "
               "reconnects\n",
               static_cast<unsigned long long>(frames),
               static_cast<unsigned long long>((*writer)->bytes()), options.request.room_id().c_str(),
               options.out_path.c_str(), absl::ToDoubleSeconds(absl::Now() - start),
               static_cast<unsigned long long>(stats.reconnects));
  return status;
}

}  // namespace smoke::client
