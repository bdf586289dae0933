#include "client/room_replica.h"

#include <atomic>
#include <utility>

#include "absl/strings/str_cat.h"

namespace smoke::client {
namespace {

// Snapshots kept for reuse: the published one, one a render thread may still hold, and the one
// being decoded. More are allocated (and dropped) only while readers hold several.
constexpr size_t kPoolSize = 4;

}  // namespace

absl::StatusOr<std::unique_ptr<RoomReplica>> RoomReplica::Start(const Connection& connection,
                                                                RoomReplicaOptions options) {
  std::unique_ptr<RoomReplica> replica(new RoomReplica(options));
  FrameSubscriptionOptions subscription = std::move(options.subscription);
  RoomReplica* self = replica.get();
  subscription.on_stream_start = [self](uint64_t epoch) { self->OnStreamStart(epoch); };
  subscription.on_frame = [self](const smoke::v1::SubscribeResponse& response,
                                 absl::Time received) { self->OnFrame(response, received); };
  absl::StatusOr<std::unique_ptr<FrameSubscription>> started =
      FrameSubscription::Start(connection, std::move(subscription));
  if (!started.ok()) return started.status();
  replica->subscription_ = *std::move(started);
  return replica;
}

RoomReplica::RoomReplica(RoomReplicaOptions options)
    : options_(std::move(options)),
      decoder_(std::make_unique<codec::FrameDecoder>(options_.decoder_limits)) {}

RoomReplica::~RoomReplica() {
  if (subscription_ != nullptr) subscription_->Stop();
}

std::shared_ptr<const RoomSnapshot> RoomReplica::WaitForSnapshot(uint64_t after_sequence,
                                                                 absl::Duration timeout) const {
  absl::MutexLock lock(&mu_);
  auto newer = [this, after_sequence]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return snapshots_ > after_sequence;
  };
  if (!mu_.AwaitWithTimeout(absl::Condition(&newer), timeout)) return nullptr;
  return Snapshot();
}

ReplicaStats RoomReplica::Stats() const {
  ReplicaStats stats;
  stats.stream = subscription_->Stats();
  absl::MutexLock lock(&mu_);
  stats.snapshots = snapshots_;
  stats.awaiting_keyframe = awaiting_keyframe_;
  stats.undecodable = undecodable_;
  stats.last_decode_error = last_decode_error_;
  return stats;
}

void RoomReplica::OnStreamStart(uint64_t epoch) {
  // A new stream may come from a restarted server whose ticks repeat the old ones: only its own
  // keyframes may anchor its deltas.
  decoder_ = std::make_unique<codec::FrameDecoder>(options_.decoder_limits);
  epoch_ = epoch;
}

struct RoomReplica::PooledSnapshot {
  RoomSnapshot snapshot;
  // True from SpareSnapshot() until the last reference to the published snapshot is dropped.
  // Cleared with release by that reference's deleter (a reader's thread), read with acquire by
  // the network thread: the reader's last reads happen before the decoder overwrites.
  std::atomic<bool> in_use{false};
};

std::shared_ptr<RoomReplica::PooledSnapshot> RoomReplica::SpareSnapshot() {
  for (const std::shared_ptr<PooledSnapshot>& pooled : pool_) {
    if (!pooled->in_use.load(std::memory_order_acquire)) {
      pooled->in_use.store(true, std::memory_order_relaxed);
      return pooled;
    }
  }
  auto fresh = std::make_shared<PooledSnapshot>();
  fresh->in_use.store(true, std::memory_order_relaxed);
  if (pool_.size() < kPoolSize) pool_.push_back(fresh);
  return fresh;
}

void RoomReplica::OnFrame(const smoke::v1::SubscribeResponse& response, absl::Time received) {
  if (options_.on_frame) options_.on_frame(response, received);
  std::shared_ptr<PooledSnapshot> pooled = SpareSnapshot();
  RoomSnapshot& snapshot = pooled->snapshot;
  absl::Status status = decoder_->Decode(response.frame(), &snapshot.frame);
  if (!status.ok()) {
    pooled->in_use.store(false, std::memory_order_relaxed);  // never published
    absl::MutexLock lock(&mu_);
    if (absl::IsFailedPrecondition(status)) {
      ++awaiting_keyframe_;
    } else {
      ++undecodable_;
    }
    last_decode_error_ = absl::Status(
        status.code(), absl::StrCat("frame at tick ", response.frame().tick(), ": ",
                                    status.message()));
    return;
  }
  snapshot.sequence = ++sequence_;
  snapshot.stream_epoch = epoch_;
  snapshot.received_time = received;
  snapshot.tick_time_unix_us = response.tick_time_unix_us();
  // The deleter keeps the pooled entry alive (a reader may outlive the replica) and marks it
  // spare once the last reference, published or held by a reader, is gone.
  std::shared_ptr<const RoomSnapshot> next(
      &snapshot, [entry = std::move(pooled)](const RoomSnapshot*) {
        entry->in_use.store(false, std::memory_order_release);
      });
  {
    absl::MutexLock lock(&published_mu_);
    published_.swap(next);
  }
  next.reset();  // the previous snapshot: marked spare here, outside the lock, if unreferenced
  absl::MutexLock lock(&mu_);
  ++snapshots_;
}

}  // namespace smoke::client
