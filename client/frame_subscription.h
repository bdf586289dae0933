// FrameSubscription: one room's Subscribe stream, read on a background thread that reconnects.
// It owns the network side of a client: open the stream with the caller's SubscribeRequest
// (channels, rate, lod, region of interest, particle budget, quantisation), hand every
// SubscribeResponse to the caller's callback, and when the stream drops, wait (ReconnectBackoff:
// exponential, jittered, capped) and open a new one. RoomReplica decodes on top of it; the
// recorder uses it directly.
//
//   FrameSubscriptionOptions options;
//   options.request.set_room_id("kitchen");
//   options.request.add_channels(smoke::v1::CHANNEL_METRICS);
//   options.on_stream_start = [](uint64_t epoch) { /* a new stream: reset decoders */ };
//   options.on_frame = [](const smoke::v1::SubscribeResponse& r, absl::Time received) { ... };
//   absl::StatusOr<std::unique_ptr<FrameSubscription>> sub =
//       FrameSubscription::Start(connection, options);
//   ...
//   SubscriptionStats stats = (*sub)->Stats();      // frames, bytes, kbit/s, reconnects, state
//   (*sub)->Stop();                                 // or let the destructor do it
//
// Reconnect policy. Any stream end that is not permanent (UNAVAILABLE from a restarting server,
// a connection reset, a deadline, an internal error) is retried after the next backoff wait;
// the wait resets once a new stream delivers a frame. A stream end with NOT_FOUND (unknown or
// deleted room), PERMISSION_DENIED, UNAUTHENTICATED, INVALID_ARGUMENT (a bad request) or
// UNIMPLEMENTED (not a smoke-server) is permanent: the thread stops, state() becomes kFailed and
// Wait() returns that status. So does exhausting ReconnectPolicy::max_attempts (the last
// attempt's error). Each attempt first waits up to connect_timeout for the channel to connect
// (gRPC's own connection backoff is reset, so the client's policy is the one that holds)
// and fails as soon as the dial does (a refused connection costs no timeout; from a channel that
// already failed, gRPC shows no new failure, so such a dial gets 500 ms).
//
// Callbacks run on the subscription's thread, one at a time, in stream order; a slow callback
// delays only this stream (the server drops frames for a slow reader, latest wins). Each new
// stream calls on_stream_start(epoch) (epoch 0 for the first) before its first frame.
//
// Thread-safety: Stats(), state(), Wait() and Stop() may be called from any thread. Stats()
// takes a mutex that the network thread holds only to update counters, never across I/O or a
// callback. Stop() must not be called from a callback. The Connection is copied (it shares the
// channel), so the caller's Connection need not outlive the subscription.
#ifndef SMOKE_CLIENT_FRAME_SUBSCRIPTION_H_
#define SMOKE_CLIENT_FRAME_SUBSCRIPTION_H_

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "client/connection.h"
#include "client/reconnect_backoff.h"
#include "smoke/v1/service.pb.h"

namespace smoke::client {

enum class ConnectionState {
  kConnecting,  // the first attempt, before any frame
  kStreaming,  // a stream is open and has delivered a frame
  kReconnecting,  // the stream dropped; waiting out a backoff or attempting again
  kFailed,  // a permanent error (Wait() returns it); the thread has ended
  kStopped,  // Stop() was called
};
const char* ConnectionStateName(ConnectionState state);

struct SubscriptionStats {
  ConnectionState state = ConnectionState::kConnecting;
  uint64_t frames = 0;  // SubscribeResponses received, every stream together
  uint64_t bytes = 0;  // their serialized size
  double frames_per_s = 0.0;  // over the last `rate_window` (or since the first frame)
  double kbit_per_s = 0.0;  // same window, 1000 bits
  uint64_t streams = 0;  // streams that delivered at least one frame
  uint64_t reconnects = 0;  // of those, the ones after the first (a drop and a resync)
  uint64_t failed_attempts = 0;  // attempts that did not get a frame, all together
  uint64_t server_dropped_frames = 0;  // the server's count for the current stream
  uint64_t last_tick = 0;  // of the latest frame
  absl::Time last_frame_time = absl::InfinitePast();  // when it was received
  absl::Status last_error;  // why the last stream or attempt ended (OK before any)
};

struct FrameSubscriptionOptions {
  smoke::v1::SubscribeRequest request;  // room_id and stream settings, sent as is
  ReconnectPolicy reconnect;
  absl::Duration rate_window = absl::Seconds(2);  // for frames_per_s and kbit_per_s
  uint64_t jitter_seed = 0;  // 0: from the clock
  std::function<void(uint64_t epoch)> on_stream_start;
  std::function<void(const smoke::v1::SubscribeResponse& response, absl::Time received)> on_frame;
};

class FrameSubscription {
 public:
  // Starts the thread. InvalidArgument for an empty room_id or a bad ReconnectPolicy (the
  // server validates the stream settings and answers INVALID_ARGUMENT, which Wait() reports).
  static absl::StatusOr<std::unique_ptr<FrameSubscription>> Start(
      const Connection& connection, FrameSubscriptionOptions options);
  ~FrameSubscription();  // Stop()
  FrameSubscription(const FrameSubscription&) = delete;
  FrameSubscription& operator=(const FrameSubscription&) = delete;

  SubscriptionStats Stats() const ABSL_LOCKS_EXCLUDED(mu_);
  ConnectionState state() const ABSL_LOCKS_EXCLUDED(mu_);

  // Waits until the thread ended by itself (kFailed) and returns its error, or
  // DeadlineExceeded when `timeout` passed first (the subscription keeps running). After Stop(),
  // Cancelled.
  absl::Status Wait(absl::Duration timeout) ABSL_LOCKS_EXCLUDED(mu_);

  // Cancels the stream, ends the thread and joins it; idempotent.
  void Stop() ABSL_LOCKS_EXCLUDED(mu_);

 private:
  FrameSubscription(const Connection& connection, FrameSubscriptionOptions options,
                    ReconnectBackoff backoff);
  void Run();
  // Dials the channel: OK once it is ready, Unavailable when the dial fails or times out.
  absl::Status Connect() ABSL_LOCKS_EXCLUDED(mu_);
  // One attempt: connect, stream until it ends. The stream's final status.
  absl::Status StreamOnce(uint64_t epoch, bool* got_frame) ABSL_LOCKS_EXCLUDED(mu_);
  // Sleeps `wait` unless Stop() comes first; false when stopping.
  bool SleepUnlessStopped(absl::Duration wait) ABSL_LOCKS_EXCLUDED(mu_);
  void Finish(ConnectionState state, absl::Status status) ABSL_LOCKS_EXCLUDED(mu_);

  const Connection connection_;
  const FrameSubscriptionOptions options_;
  const std::unique_ptr<smoke::v1::SmokeService::Stub> stub_;
  ReconnectBackoff backoff_;  // network thread only

  mutable absl::Mutex mu_;
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  bool done_ ABSL_GUARDED_BY(mu_) = false;
  absl::Status final_status_ ABSL_GUARDED_BY(mu_);
  grpc::ClientContext* context_ ABSL_GUARDED_BY(mu_) = nullptr;  // the open stream's, to cancel
  SubscriptionStats stats_ ABSL_GUARDED_BY(mu_);
  absl::Time first_frame_time_ ABSL_GUARDED_BY(mu_) = absl::InfiniteFuture();
  std::deque<std::pair<absl::Time, uint64_t>> recent_ ABSL_GUARDED_BY(mu_);  // (time, bytes)
  std::thread thread_;
};

// Whether a stream that ended with `status` must not be retried (see the top).
bool IsPermanentSubscribeError(const absl::Status& status);

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_FRAME_SUBSCRIPTION_H_
