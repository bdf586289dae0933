#include "server/service/frame_hub.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "absl/strings/str_cat.h"

namespace smoke::service {

absl::StatusOr<std::shared_ptr<FrameStream>> FrameHub::Add(const FrameSetting& setting,
                                                           FrameSink* sink) {
  const std::string key = setting.Key();
  auto it = streams_.find(key);
  if (it == streams_.end()) {
    codec::FrameEncoderOptions options;
    options.grid.lod = setting.lod;
    options.grid.roi_m = setting.roi_m;
    options.particles.budget = setting.particle_budget;
    options.particles.position_bits = setting.position_bits;
    options.particles.max_position_error_m = setting.max_position_error_m;
    options.particles.heat_bits = setting.heat_bits;
    absl::StatusOr<codec::FrameEncoder> encoder = codec::FrameEncoder::Create(options);
    if (!encoder.ok()) return encoder.status();
    std::shared_ptr<FrameStream> stream(new FrameStream(setting, *std::move(encoder)));
    it = streams_.emplace(key, std::move(stream)).first;
  }
  it->second->sinks_.push_back(sink);
  it->second->RequestKeyframe();
  return it->second;
}

void FrameHub::Remove(FrameStream* stream, FrameSink* sink) {
  auto it = streams_.find(stream->setting().Key());
  if (it == streams_.end() || it->second.get() != stream) return;
  std::vector<FrameSink*>& sinks = it->second->sinks_;
  sinks.erase(std::remove(sinks.begin(), sinks.end(), sink), sinks.end());
  if (sinks.empty()) streams_.erase(it);
}

void FrameHub::CloseAll(const absl::Status& status) {
  auto streams = std::move(streams_);
  streams_.clear();
  for (auto& [key, stream] : streams) {
    for (FrameSink* sink : stream->sinks_) sink->Close(status);
    stream->sinks_.clear();
  }
}

void FrameHub::ForceKeyframes() {
  for (auto& [key, stream] : streams_) stream->RequestKeyframe();
}

size_t FrameHub::subscribers() const {
  size_t n = 0;
  for (const auto& [key, stream] : streams_) n += stream->sinks_.size();
  return n;
}

absl::Status FrameHub::Publish(RoomSimulation& sim, int64_t tick_time_unix_us) {
  const uint64_t tick = sim.tick();
  bool want_density = false;
  bool want_particles = false;
  bool want_metrics = false;
  bool any_due = false;
  for (const auto& [key, stream] : streams_) {
    const FrameSetting& s = stream->setting_;
    if (stream->sinks_.empty() || tick % s.period_ticks != 0) continue;
    any_due = true;
    want_density |= s.grid;
    want_particles |= s.particles;
    want_metrics |= s.metrics;
  }
  if (!any_due) return absl::OkStatus();

  if (want_density) {
    if (absl::Status st = sim.ReadDensity(&counts_); !st.ok()) return st;
  }
  if (want_particles) {
    if (absl::Status st = sim.ReadParticles(&particles_, &kick_); !st.ok()) return st;
  }
  if (want_metrics) {
    if (absl::Status st = sim.FillMetrics(&frame_metrics_); !st.ok()) return st;
  }

  codec::GridInput grid;
  grid.nx = sim.nx();
  grid.ny = sim.ny();
  grid.nz = sim.nz();
  grid.cell_size_m = sim.cell_size_m();
  grid.counts = counts_;
  codec::ParticleInput particles;
  particles.bounds = sim.bounds();
  particles.x = particles_.x;
  particles.y = particles_.y;
  particles.z = particles_.z;
  particles.heat = particles_.heat;
  particles.id = particles_.id;
  particles.kick = kick_;

  for (auto& [key, stream] : streams_) {
    const FrameSetting& s = stream->setting_;
    if (stream->sinks_.empty() || tick % s.period_ticks != 0) continue;
    const auto start = std::chrono::steady_clock::now();
    if (stream->keyframe_wanted_.exchange(false, std::memory_order_relaxed)) {
      stream->encoder_.ForceKeyframe();
    }
    codec::FrameInput input;
    input.room_id = room_id_;
    input.tick = tick;
    input.time_s = sim.time_s();
    input.grid = s.grid ? &grid : nullptr;
    input.particles = s.particles ? &particles : nullptr;
    input.metrics = s.metrics ? &frame_metrics_ : nullptr;
    if (absl::Status st = stream->encoder_.Encode(input, &frame_); !st.ok()) {
      return absl::InternalError(absl::StrCat("encoding the frame of tick ", tick, ": ",
                                              st.message()));
    }
    if (s.metrics && s.particles) {
      frame_.mutable_metrics()->mutable_particles()->set_sent(frame_.particles().count());
    }
    auto shared = std::make_shared<SharedFrame>();
    const size_t size = frame_.ByteSizeLong();
    shared->bytes = grpc::Slice(size);
    frame_.SerializeWithCachedSizesToArray(const_cast<uint8_t*>(shared->bytes.begin()));
    shared->tick = tick;
    const bool has_parts = frame_.has_grid() || frame_.has_particles();
    shared->self_contained = frame_.keyframe() || !has_parts;
    shared->keyframe_tick = frame_.has_grid()        ? frame_.grid().keyframe_tick()
                            : frame_.has_particles() ? frame_.particles().keyframe_tick()
                                                     : tick;
    shared->tick_time_unix_us = tick_time_unix_us;
    metrics_->frames_encoded.fetch_add(1, std::memory_order_relaxed);
    metrics_->encode_seconds.Observe(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    std::shared_ptr<const SharedFrame> frame = std::move(shared);
    for (FrameSink* sink : stream->sinks_) sink->Offer(frame);
  }
  return absl::OkStatus();
}

}  // namespace smoke::service
