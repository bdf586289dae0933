#include "client/frame_subscription.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "absl/strings/str_cat.h"
#include "grpcpp/channel.h"

namespace smoke::client {
namespace {

constexpr absl::Duration kConnectSlice = absl::Milliseconds(100);  // Stop() latency while dialing
// How long a dial from a channel already in TRANSIENT_FAILURE may take before the attempt
// counts as failed (loopback and LAN dials take milliseconds; a slower one keeps going in the
// background and the next attempt finds the channel ready).
constexpr absl::Duration kDialWindow = absl::Milliseconds(500);

const char* ChannelStateName(grpc_connectivity_state state) {
  switch (state) {
    case GRPC_CHANNEL_IDLE:
      return "idle";
    case GRPC_CHANNEL_CONNECTING:
      return "connecting";
    case GRPC_CHANNEL_READY:
      return "ready";
    case GRPC_CHANNEL_TRANSIENT_FAILURE:
      return "transient failure";
    case GRPC_CHANNEL_SHUTDOWN:
      return "shut down";
  }
  return "unknown";
}

}  // namespace

const char* ConnectionStateName(ConnectionState state) {
  switch (state) {
    case ConnectionState::kConnecting:
      return "connecting";
    case ConnectionState::kStreaming:
      return "streaming";
    case ConnectionState::kReconnecting:
      return "reconnecting";
    case ConnectionState::kFailed:
      return "failed";
    case ConnectionState::kStopped:
      return "stopped";
  }
  return "unknown";
}

bool IsPermanentSubscribeError(const absl::Status& status) {
  switch (status.code()) {
    case absl::StatusCode::kNotFound:
    case absl::StatusCode::kPermissionDenied:
    case absl::StatusCode::kUnauthenticated:
    case absl::StatusCode::kInvalidArgument:
    case absl::StatusCode::kUnimplemented:
      return true;
    default:
      return false;
  }
}

absl::StatusOr<std::unique_ptr<FrameSubscription>> FrameSubscription::Start(
    const Connection& connection, FrameSubscriptionOptions options) {
  if (options.request.room_id().empty()) {
    return absl::InvalidArgumentError("request.room_id: empty");
  }
  if (options.rate_window <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("rate_window: must be > 0");
  }
  uint64_t seed = options.jitter_seed;
  if (seed == 0) seed = static_cast<uint64_t>(absl::ToUnixNanos(absl::Now()));
  absl::StatusOr<ReconnectBackoff> backoff = ReconnectBackoff::Create(options.reconnect, seed);
  if (!backoff.ok()) return backoff.status();
  std::unique_ptr<FrameSubscription> subscription(
      new FrameSubscription(connection, std::move(options), *std::move(backoff)));
  subscription->thread_ = std::thread([s = subscription.get()] { s->Run(); });
  return subscription;
}

FrameSubscription::FrameSubscription(const Connection& connection,
                                     FrameSubscriptionOptions options, ReconnectBackoff backoff)
    : connection_(connection),
      options_(std::move(options)),
      stub_(connection_.Stub()),
      backoff_(std::move(backoff)) {}

FrameSubscription::~FrameSubscription() { Stop(); }

void FrameSubscription::Stop() {
  {
    absl::MutexLock lock(&mu_);
    stopping_ = true;
    if (context_ != nullptr) context_->TryCancel();
  }
  if (thread_.joinable()) thread_.join();
}

SubscriptionStats FrameSubscription::Stats() const {
  absl::MutexLock lock(&mu_);
  SubscriptionStats stats = stats_;
  const absl::Time now = absl::Now();
  if (first_frame_time_ < now) {
    const absl::Time since = now - options_.rate_window;
    uint64_t frames = 0;
    uint64_t bytes = 0;
    for (const auto& [time, size] : recent_) {
      if (time < since) continue;
      ++frames;
      bytes += size;
    }
    // Young streams are measured since their first frame, but over at least half a second so
    // that one frame does not read as a thousand per second.
    const absl::Duration span =
        std::max(std::min(options_.rate_window, now - first_frame_time_), absl::Milliseconds(500));
    const double span_s = absl::ToDoubleSeconds(span);
    stats.frames_per_s = static_cast<double>(frames) / span_s;
    stats.kbit_per_s = static_cast<double>(bytes) * 8.0 / 1000.0 / span_s;
  }
  return stats;
}

ConnectionState FrameSubscription::state() const {
  absl::MutexLock lock(&mu_);
  return stats_.state;
}

absl::Status FrameSubscription::Wait(absl::Duration timeout) {
  absl::MutexLock lock(&mu_);
  if (!mu_.AwaitWithTimeout(absl::Condition(&done_), timeout)) {
    return absl::DeadlineExceededError(
        absl::StrCat("subscription to room \"", options_.request.room_id(), "\" still running after ",
                     absl::FormatDuration(timeout)));
  }
  return final_status_;
}

bool FrameSubscription::SleepUnlessStopped(absl::Duration wait) {
  absl::MutexLock lock(&mu_);
  mu_.AwaitWithTimeout(absl::Condition(&stopping_), wait);
  return !stopping_;
}

void FrameSubscription::Finish(ConnectionState state, absl::Status status) {
  absl::MutexLock lock(&mu_);
  stats_.state = stopping_ ? ConnectionState::kStopped : state;
  final_status_ = stopping_ ? absl::CancelledError("subscription stopped") : std::move(status);
  done_ = true;
}

void FrameSubscription::Run() {
  uint64_t epoch = 0;
  int consecutive_failures = 0;
  while (true) {
    bool got_frame = false;
    absl::Status status = StreamOnce(epoch, &got_frame);
    if (status.ok()) {
      status = absl::UnavailableError("the server ended the stream without an error");
    }
    {
      absl::MutexLock lock(&mu_);
      if (stopping_) break;
      stats_.last_error = status;
      if (!got_frame) ++stats_.failed_attempts;
    }
    if (got_frame) {
      ++epoch;
      backoff_.Reset();
      consecutive_failures = 0;
    } else {
      ++consecutive_failures;
    }
    if (IsPermanentSubscribeError(status)) {
      Finish(ConnectionState::kFailed, status);
      return;
    }
    const int max_attempts = options_.reconnect.max_attempts;
    if (max_attempts > 0 && consecutive_failures >= max_attempts) {
      Finish(ConnectionState::kFailed,
             absl::Status(status.code(), absl::StrCat("gave up after ", consecutive_failures,
                                                      " failed attempts; last: ",
                                                      status.message())));
      return;
    }
    {
      absl::MutexLock lock(&mu_);
      stats_.state = ConnectionState::kReconnecting;
    }
    if (!SleepUnlessStopped(backoff_.Next())) break;
  }
  Finish(ConnectionState::kStopped, absl::CancelledError("subscription stopped"));
}

absl::Status FrameSubscription::Connect() {
  // gRPC's channel keeps a reconnect backoff of its own (up to two minutes); ours decides, so
  // each attempt dials now and fails as soon as the dial does.
  const std::shared_ptr<grpc::Channel>& channel = connection_.channel();
  grpc::experimental::ChannelResetConnectionBackoff(channel.get());
  const absl::Time begin = absl::Now();
  const absl::Time deadline = begin + options_.reconnect.connect_timeout;
  grpc_connectivity_state state = channel->GetState(/*try_to_connect=*/true);
  // A failed dial shows as a change to TRANSIENT_FAILURE, except when the channel is in it
  // already: gRPC keeps it there while it redials (sticky failure) and only READY would show.
  // Then the dial the reset started gets kDialWindow to succeed.
  bool dialed = false;  // a state change seen since the reset
  while (state != GRPC_CHANNEL_READY) {
    const absl::Time now = absl::Now();
    if (state == GRPC_CHANNEL_SHUTDOWN ||
        (state == GRPC_CHANNEL_TRANSIENT_FAILURE && (dialed || now - begin >= kDialWindow))) {
      return absl::UnavailableError(absl::StrCat("cannot connect to ", connection_.address(),
                                                 " (channel ", ChannelStateName(state), ")"));
    }
    {
      absl::MutexLock lock(&mu_);
      if (stopping_) return absl::CancelledError("subscription stopped");
    }
    if (now >= deadline) {
      return absl::UnavailableError(absl::StrCat(
          "cannot connect to ", connection_.address(), " within ",
          absl::FormatDuration(options_.reconnect.connect_timeout), " (channel ",
          ChannelStateName(state), ")"));
    }
    if (channel->WaitForStateChange(state,
                                    absl::ToChronoTime(std::min(deadline, now + kConnectSlice)))) {
      dialed = true;
    }
    state = channel->GetState(/*try_to_connect=*/true);
  }
  return absl::OkStatus();
}

absl::Status FrameSubscription::StreamOnce(uint64_t epoch, bool* got_frame) {
  *got_frame = false;
  if (absl::Status connected = Connect(); !connected.ok()) return connected;
  std::unique_ptr<grpc::ClientContext> context = connection_.NewContext();
  {
    absl::MutexLock lock(&mu_);
    if (stopping_) return absl::CancelledError("subscription stopped");
    context_ = context.get();
  }
  std::unique_ptr<grpc::ClientReader<smoke::v1::SubscribeResponse>> reader =
      stub_->Subscribe(context.get(), options_.request);
  smoke::v1::SubscribeResponse response;
  while (reader->Read(&response)) {
    const absl::Time received = absl::Now();
    const uint64_t bytes = response.ByteSizeLong();
    if (!*got_frame && options_.on_stream_start) options_.on_stream_start(epoch);
    {
      absl::MutexLock lock(&mu_);
      if (!*got_frame) {
        ++stats_.streams;
        if (stats_.streams > 1) ++stats_.reconnects;
        stats_.state = ConnectionState::kStreaming;
        if (first_frame_time_ == absl::InfiniteFuture()) first_frame_time_ = received;
      }
      ++stats_.frames;
      stats_.bytes += bytes;
      stats_.server_dropped_frames = response.dropped_frames();
      stats_.last_tick = response.frame().tick();
      stats_.last_frame_time = received;
      recent_.emplace_back(received, bytes);
      while (!recent_.empty() && recent_.front().first < received - options_.rate_window) {
        recent_.pop_front();
      }
    }
    *got_frame = true;
    if (options_.on_frame) options_.on_frame(response, received);
  }
  const grpc::Status status = reader->Finish();
  {
    absl::MutexLock lock(&mu_);
    context_ = nullptr;
  }
  return FromGrpcStatus(status);
}

}  // namespace smoke::client
