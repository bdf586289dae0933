// FrameHub: one room's fan-out. Subscribers with the same FrameSetting (once Snapped) share one
// FrameStream: one encoder, and the same serialized frame bytes for every subscriber of the
// stream. Each stream fits its bandwidth budget: a codec::StreamLevelController picks its level
// from the room's size at its first frame, then from the bytes it encodes, and every frame says
// what it chose (Frame.stream). Distinct streams and subscribers are capped (FrameHubLimits),
// per room and per token in the room: over a cap Add answers ResourceExhausted. The hub
// is the only place that decides what is read back and encoded: on a step where no stream is
// due nothing is; otherwise the density grid is read only when a due stream wants the grid, the
// particles only when one wants particles, the metrics (RoomSimulation::FillMetrics) only when
// one wants metrics, the soot and temperature fields (RoomSimulation::ReadCellFields) only when
// one wants either, and each due stream encodes once.
//
//   FrameHub hub("r1", &metrics);
//   absl::StatusOr<std::shared_ptr<FrameStream>> stream = hub.Add(setting, &sink);
//   RETURN_IF_ERROR(hub.Publish(sim, tick_time_unix_us));  // after every step
//   hub.Remove(stream->get(), &sink);
//
// Sinks (subscribers) receive shared, immutable frames through FrameSink::Offer, which must
// not block: a subscriber queues the frame (latest wins) and writes it when its stream is free.
//
// Thread-safety: not thread-safe; the Room calls it under its mutex. FrameStream's
// RequestKeyframe may be called from any thread.
#ifndef SMOKE_SERVER_SERVICE_FRAME_HUB_H_
#define SMOKE_SERVER_SERVICE_FRAME_HUB_H_

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "codec/frame_codec.h"
#include "grpcpp/support/slice.h"
#include "server/service/frame_setting.h"
#include "server/service/room_simulation.h"
#include "server/service/server_metrics.h"
#include "codec/stream_level.h"
#include "server/sim/particle_set.h"

namespace smoke::service {

// One encoded frame, shared read-only by every subscriber of its stream.
struct SharedFrame {
  grpc::Slice bytes;  // a serialized smoke.v1.Frame
  uint64_t tick = 0;
  // True when it decodes on its own (a keyframe, or a metrics-only frame).
  bool self_contained = false;
  uint64_t keyframe_tick = 0;  // the keyframe it is a delta against; its own tick if keyframe
  int64_t tick_time_unix_us = 0;
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // A new frame of the sink's stream. Must not block and must not call back into the room.
  virtual void Offer(std::shared_ptr<const SharedFrame> frame) = 0;
  // The stream ends (room deleted, server shutting down): finish with `status`. The hub has
  // already forgotten the sink. Must not call back into the room.
  virtual void Close(const absl::Status& status) = 0;
};

// Caps per room. A token's streams are those it has a subscriber in.
struct FrameHubLimits {
  int max_streams = 16;  // distinct encoders in the room
  int max_streams_per_owner = 8;  // distinct encoders one token's subscribers use
  int max_subscribers_per_owner = 128;  // subscribers of one token in the room
};

class FrameStream {
 public:
  const FrameSetting& setting() const { return setting_; }
  // The next frame of this stream is a keyframe (a subscriber lost its keyframe).
  void RequestKeyframe() { keyframe_wanted_.store(true, std::memory_order_relaxed); }
  size_t sinks() const { return sinks_.size(); }

 private:
  friend class FrameHub;
  struct Subscriber {
    FrameSink* sink;
    std::string owner;
  };
  FrameStream(const FrameSetting& setting, const codec::FrameEncoderOptions& requested,
              codec::FrameEncoder encoder)
      : setting_(setting),
        requested_(requested),
        encoder_(std::move(encoder)),
        controller_(setting.max_kbit_per_s) {}
  bool HasOwner(const std::string& owner) const;

  FrameSetting setting_;
  codec::FrameEncoderOptions requested_;  // the top level: the setting as asked
  codec::FrameEncoderOptions options_;  // at the controller's level, once started
  codec::FrameEncoder encoder_;
  codec::StreamLevelController controller_;
  bool started_ = false;  // the controller has made its first guess
  // Simulated time of the last frame encoded; NaN before the first.
  double last_time_s_ = std::numeric_limits<double>::quiet_NaN();
  std::vector<Subscriber> sinks_;
  std::atomic<bool> keyframe_wanted_{true};
};

class FrameHub {
 public:
  FrameHub(std::string room_id, ServerMetrics* metrics, const FrameHubLimits& limits = {})
      : room_id_(std::move(room_id)), metrics_(metrics), limits_(limits) {}

  // Adds `sink`, subscribed by token `setting.owner`, to the stream of Snapped(setting) (created
  // on first use); the stream's next frame is a keyframe. InvalidArgument when the codec rejects
  // the setting; ResourceExhausted over a FrameHubLimits cap (the message names it).
  absl::StatusOr<std::shared_ptr<FrameStream>> Add(const FrameSetting& setting, FrameSink* sink);
  // Removes `sink` from `stream`; a stream without sinks is dropped. No-op when absent.
  void Remove(FrameStream* stream, FrameSink* sink);
  // Closes and forgets every sink.
  void CloseAll(const absl::Status& status);
  // Every stream's next frame is a keyframe (after a reset).
  void ForceKeyframes();

  // Encodes and offers the frames due at the simulation's current tick. Errors: the read-back
  // (Unavailable for a lost GPU) and the encoder (an internal error).
  absl::Status Publish(RoomSimulation& sim, int64_t tick_time_unix_us);

  size_t subscribers() const;
  size_t streams() const { return streams_.size(); }

 private:
  absl::Status CheckLimits(const std::string& key, const std::string& owner) const;
  absl::StatusOr<std::shared_ptr<FrameStream>> NewStream(const FrameSetting& setting) const;
  // Starts the stream's controller, or moves it to the level its controller chose.
  absl::Status FitLevel(FrameStream& stream, const RoomSimulation& sim);
  // The read-back of one Publish, as codec inputs.
  struct Inputs {
    codec::GridInput grid;
    codec::ParticleInput particles;
    codec::FieldInput soot_kg_m3;
    codec::FieldInput temperature_c;
  };
  // Reads back what the streams due at this tick want.
  absl::StatusOr<Inputs> ReadBack(RoomSimulation& sim);
  absl::Status EncodeStream(FrameStream& stream, const RoomSimulation& sim, const Inputs& inputs,
                            int64_t tick_time_unix_us);
  void FillChoice(const FrameStream& stream, smoke::v1::StreamChoice* out) const;

  std::string room_id_;
  ServerMetrics* metrics_;
  FrameHubLimits limits_;
  absl::flat_hash_map<std::string, std::shared_ptr<FrameStream>> streams_;
  // Read-back buffers, reused.
  std::vector<uint32_t> counts_;
  std::vector<float> soot_kg_m3_;
  std::vector<float> temperature_c_;
  sim::ParticleSet particles_;
  codec::ParticleInput::Kick kick_;  // with particles_: the kick and move counter at the read
  smoke::v1::Frame frame_;
  smoke::v1::FrameMetrics frame_metrics_;
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_FRAME_HUB_H_
