// RoomReplica: a game's local copy of one room's smoke, kept current from the server's frame
// stream, and handed to the render thread as immutable snapshots without ever blocking it.
//
//   absl::StatusOr<Connection> connection = Connection::Open(connection_options);
//   RoomReplicaOptions options;
//   options.subscription.request.set_room_id("kitchen");
//   options.subscription.request.add_channels(smoke::v1::CHANNEL_GRID);
//   options.subscription.request.add_channels(smoke::v1::CHANNEL_PARTICLES);
//   options.subscription.request.add_channels(smoke::v1::CHANNEL_METRICS);
//   options.subscription.request.set_rate_hz(20);
//   absl::StatusOr<std::unique_ptr<RoomReplica>> replica = RoomReplica::Start(*connection, options);
//
//   // Render thread, every frame: never waits for the network.
//   std::shared_ptr<const RoomSnapshot> snapshot = (*replica)->Snapshot();
//   if (snapshot != nullptr) Draw(snapshot->frame.grid, snapshot->frame.particles);
//
// What a snapshot is. One decoded smoke.v1.Frame: the density grid, the particle batch and the
// metrics (layer height, probes, fires, counts) of the same tick, with the simulated time and
// when it arrived. Snapshots are immutable once published; a newer frame publishes a new one
// and never touches one a reader holds.
//
// Threading. A FrameSubscription thread reads the stream and decodes each frame with a
// codec::FrameDecoder into a spare snapshot (a small pool; a snapshot's last reference, on
// whichever thread drops it, marks it spare with one atomic store), then publishes it by
// swapping one std::shared_ptr under a reader-writer mutex held only for that pointer copy or
// swap, never across decoding or I/O: Snapshot() never waits on the network thread. (Not
// std::atomic<std::shared_ptr>: GCC 12's libstdc++ releases its spin bit with a relaxed store
// in load(), a data race with the next store that ThreadSanitizer reports.) A snapshot a reader
// holds stays valid after the replica is destroyed. Stats() takes a mutex the network thread
// holds only to copy counters. WaitForSnapshot() is for tools and tests.
//
// Reconnects and resync. As FrameSubscription (exponential backoff with jitter, capped;
// permanent errors stop it). Each new stream starts with a fresh decoder, so a delta is never
// applied to a keyframe of an earlier stream (or of a restarted server): frames that cannot be
// decoded yet (FailedPrecondition, waiting for a keyframe) are counted and skipped, and the
// replica resyncs at the next keyframe, which the server sends to every new subscriber first.
// Until then Snapshot() keeps returning the last good snapshot. Frames that are corrupt
// (DataLoss and the other decoder errors) are counted as undecodable and skipped.
//
// Errors: Start() as FrameSubscription::Start. Wait() reports why the replica stopped by itself
// (NOT_FOUND room, PERMISSION_DENIED, UNAUTHENTICATED, INVALID_ARGUMENT request, or the last
// error after ReconnectPolicy::max_attempts).
#ifndef SMOKE_CLIENT_ROOM_REPLICA_H_
#define SMOKE_CLIENT_ROOM_REPLICA_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "client/connection.h"
#include "client/frame_subscription.h"
#include "codec/frame_codec.h"
#include "smoke/v1/service.pb.h"

namespace smoke::client {

struct RoomSnapshot {
  uint64_t sequence = 0;  // 1 for the first snapshot published, +1 for each after it
  uint64_t stream_epoch = 0;  // the stream it came from: 0 first, +1 per reconnect
  absl::Time received_time;  // when its frame arrived
  int64_t tick_time_unix_us = 0;  // when the server finished the frame's step
  codec::DecodedFrame frame;  // room_id, tick, time_s, grid, particles, metrics
};

struct ReplicaStats {
  SubscriptionStats stream;  // frames, bytes, rates, reconnects, state (frame_subscription.h)
  uint64_t snapshots = 0;  // frames decoded and published
  uint64_t awaiting_keyframe = 0;  // frames skipped before a (re)sync keyframe
  uint64_t undecodable = 0;  // frames skipped because they did not decode (corrupt, too big)
  absl::Status last_decode_error;  // the latest of either kind (OK before any)
};

struct RoomReplicaOptions {
  FrameSubscriptionOptions subscription;  // its on_stream_start / on_frame are the replica's
  codec::FrameDecoderLimits decoder_limits;
  // Optional: every SubscribeResponse as received, before it is decoded, on the network thread
  // (e.g. to record the stream while watching it). Keep it short: the next frame waits for it.
  std::function<void(const smoke::v1::SubscribeResponse& response, absl::Time received)> on_frame;
};

class RoomReplica {
 public:
  static absl::StatusOr<std::unique_ptr<RoomReplica>> Start(const Connection& connection,
                                                            RoomReplicaOptions options);
  ~RoomReplica();  // Stop()
  RoomReplica(const RoomReplica&) = delete;
  RoomReplica& operator=(const RoomReplica&) = delete;

  // The latest decoded frame, or null before the first. Never waits on decoding or I/O; any
  // thread.
  std::shared_ptr<const RoomSnapshot> Snapshot() const ABSL_LOCKS_EXCLUDED(published_mu_) {
    absl::ReaderMutexLock lock(&published_mu_);
    return published_;
  }

  // Waits up to `timeout` for a snapshot with sequence > `after_sequence`; null on timeout
  // (check Wait(absl::ZeroDuration()) for a replica that stopped). Not for the render thread.
  std::shared_ptr<const RoomSnapshot> WaitForSnapshot(uint64_t after_sequence,
                                                      absl::Duration timeout) const
      ABSL_LOCKS_EXCLUDED(mu_);

  ReplicaStats Stats() const ABSL_LOCKS_EXCLUDED(mu_);
  // As FrameSubscription::Wait.
  absl::Status Wait(absl::Duration timeout) { return subscription_->Wait(timeout); }
  void Stop() { subscription_->Stop(); }

 private:
  explicit RoomReplica(RoomReplicaOptions options);
  // Network thread.
  void OnStreamStart(uint64_t epoch);
  void OnFrame(const smoke::v1::SubscribeResponse& response, absl::Time received)
      ABSL_LOCKS_EXCLUDED(mu_);
  struct PooledSnapshot;
  // A snapshot no reference points to (marked in use), from the pool or new.
  std::shared_ptr<PooledSnapshot> SpareSnapshot();

  const RoomReplicaOptions options_;
  // Network thread only.
  std::unique_ptr<codec::FrameDecoder> decoder_;
  uint64_t epoch_ = 0;
  uint64_t sequence_ = 0;
  std::vector<std::shared_ptr<PooledSnapshot>> pool_;

  // Held only to copy (readers) or swap (the network thread) the pointer.
  mutable absl::Mutex published_mu_;
  std::shared_ptr<const RoomSnapshot> published_ ABSL_GUARDED_BY(published_mu_);

  mutable absl::Mutex mu_;
  uint64_t snapshots_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t awaiting_keyframe_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t undecodable_ ABSL_GUARDED_BY(mu_) = 0;
  absl::Status last_decode_error_ ABSL_GUARDED_BY(mu_);

  std::unique_ptr<FrameSubscription> subscription_;  // last: its thread stops first
};

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_ROOM_REPLICA_H_
