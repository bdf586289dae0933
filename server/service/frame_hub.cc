#include "server/service/frame_hub.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "absl/strings/str_cat.h"

namespace smoke::service {
namespace {

codec::FrameEncoderOptions RequestedOptions(const FrameSetting& setting) {
  codec::FrameEncoderOptions options;
  options.grid.lod = setting.lod;
  options.grid.roi_m = setting.roi_m;
  options.particles.budget = setting.particle_budget;
  options.particles.position_bits = setting.position_bits;
  options.particles.max_position_error_m = setting.max_position_error_m;
  options.particles.heat_bits = setting.heat_bits;
  return options;
}

bool Due(const FrameStream& stream, uint64_t tick) {
  return stream.sinks() > 0 && tick % stream.setting().period_ticks == 0;
}

}  // namespace

bool FrameStream::HasOwner(const std::string& owner) const {
  return std::any_of(sinks_.begin(), sinks_.end(),
                     [&](const Subscriber& s) { return s.owner == owner; });
}

absl::Status FrameHub::CheckLimits(const std::string& key, const std::string& owner) const {
  const bool new_stream = !streams_.contains(key);
  size_t owner_streams = 0;
  size_t owner_sinks = 0;
  for (const auto& [k, stream] : streams_) {
    if (stream->HasOwner(owner)) ++owner_streams;
    for (const FrameStream::Subscriber& s : stream->sinks_) owner_sinks += s.owner == owner;
  }
  const std::string room = absl::StrCat("room \"", room_id_, "\": ");
  if (new_stream && streams_.size() >= static_cast<size_t>(limits_.max_streams)) {
    return absl::ResourceExhaustedError(absl::StrCat(
        room, "has its limit of ", limits_.max_streams,
        " distinct stream settings; subscribe with a setting already streamed (settings snap to "
        "levels: rates, regions, budgets)"));
  }
  if (owner_sinks >= static_cast<size_t>(limits_.max_subscribers_per_owner)) {
    return absl::ResourceExhaustedError(absl::StrCat(room, "token \"", owner, "\" has its limit of ",
                                                     limits_.max_subscribers_per_owner,
                                                     " subscribers in this room"));
  }
  const bool owner_new_stream = new_stream || !streams_.at(key)->HasOwner(owner);
  if (owner_new_stream && owner_streams >= static_cast<size_t>(limits_.max_streams_per_owner)) {
    return absl::ResourceExhaustedError(absl::StrCat(
        room, "token \"", owner, "\" has its limit of ", limits_.max_streams_per_owner,
        " distinct stream settings in this room; subscribe with one of its settings"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::shared_ptr<FrameStream>> FrameHub::NewStream(
    const FrameSetting& setting) const {
  const codec::FrameEncoderOptions requested = RequestedOptions(setting);
  absl::StatusOr<codec::FrameEncoder> encoder = codec::FrameEncoder::Create(requested);
  if (!encoder.ok()) return encoder.status();
  return std::shared_ptr<FrameStream>(new FrameStream(setting, requested, *std::move(encoder)));
}

absl::StatusOr<std::shared_ptr<FrameStream>> FrameHub::Add(const FrameSetting& requested,
                                                           FrameSink* sink) {
  const FrameSetting setting = Snapped(requested);
  const std::string key = setting.Key();
  if (absl::Status s = CheckLimits(key, setting.owner); !s.ok()) return s;
  auto it = streams_.find(key);
  if (it == streams_.end()) {
    absl::StatusOr<std::shared_ptr<FrameStream>> stream = NewStream(setting);
    if (!stream.ok()) return stream.status();
    it = streams_.emplace(key, *std::move(stream)).first;
  }
  it->second->sinks_.push_back({sink, setting.owner});
  it->second->RequestKeyframe();
  return it->second;
}

void FrameHub::Remove(FrameStream* stream, FrameSink* sink) {
  auto it = streams_.find(stream->setting().Key());
  if (it == streams_.end() || it->second.get() != stream) return;
  std::vector<FrameStream::Subscriber>& sinks = it->second->sinks_;
  sinks.erase(std::remove_if(sinks.begin(), sinks.end(),
                             [&](const FrameStream::Subscriber& s) { return s.sink == sink; }),
              sinks.end());
  if (sinks.empty()) streams_.erase(it);
}

void FrameHub::CloseAll(const absl::Status& status) {
  auto streams = std::move(streams_);
  streams_.clear();
  for (auto& [key, stream] : streams) {
    for (const FrameStream::Subscriber& s : stream->sinks_) s.sink->Close(status);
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

absl::Status FrameHub::FitLevel(FrameStream& stream, const RoomSimulation& sim) {
  const FrameSetting& s = stream.setting_;
  if (!s.HasParts()) return absl::OkStatus();  // metrics only: nothing to fit
  if (!stream.started_) {
    codec::EstimateInputs inputs;
    inputs.nx = sim.nx();
    inputs.ny = sim.ny();
    inputs.nz = sim.nz();
    inputs.bounds = sim.bounds();
    inputs.alive = particles_.size();
    inputs.rate_hz = 1.0 / (static_cast<double>(s.period_ticks) * sim.dt_s());
    inputs.grid = s.grid;
    inputs.fields = (s.soot ? 1 : 0) + (s.temperature ? 1 : 0);
    inputs.particles = s.particles;
    stream.controller_.Start(stream.requested_, inputs);
  }
  const codec::FrameEncoderOptions options =
      codec::ApplyLevel(stream.requested_, stream.controller_.level(), sim.bounds());
  if (stream.started_ && stream.options_.grid.lod == options.grid.lod &&
      stream.options_.particles.budget == options.particles.budget &&
      stream.options_.particle_every == options.particle_every &&
      stream.options_.particles.heat_bits == options.particles.heat_bits &&
      stream.options_.particles.max_position_error_m == options.particles.max_position_error_m) {
    return absl::OkStatus();
  }
  absl::StatusOr<codec::FrameEncoder> encoder = codec::FrameEncoder::Create(options);
  if (!encoder.ok()) return encoder.status();
  stream.encoder_ = *std::move(encoder);  // a new encoder starts with a keyframe
  stream.options_ = options;
  stream.started_ = true;
  return absl::OkStatus();
}

void FrameHub::FillChoice(const FrameStream& stream, smoke::v1::StreamChoice* out) const {
  const codec::FrameEncoderOptions& o = stream.options_;
  out->set_level(static_cast<uint32_t>(stream.controller_.level()));
  out->set_levels(static_cast<uint32_t>(codec::kStreamLevels.size()));
  out->set_budget_kbit_per_s(stream.controller_.budget_kbit_s());
  out->set_lod(static_cast<uint32_t>(o.grid.lod));
  out->set_particle_budget(static_cast<uint32_t>(o.particles.budget));
  out->set_particle_every(static_cast<uint32_t>(o.particle_every));
  out->set_heat_bits(static_cast<uint32_t>(o.particles.heat_bits));
  out->set_max_position_error_m(o.particles.max_position_error_m);
  out->set_measured_kbit_per_s(stream.controller_.measured_kbit_s());
}

absl::StatusOr<FrameHub::Inputs> FrameHub::ReadBack(RoomSimulation& sim) {
  const uint64_t tick = sim.tick();
  bool want_density = false, want_particles = false, want_metrics = false, want_fields = false;
  for (const auto& [key, stream] : streams_) {
    if (!Due(*stream, tick)) continue;
    const FrameSetting& s = stream->setting_;
    want_density |= s.grid;
    want_particles |= s.particles;
    want_metrics |= s.metrics;
    want_fields |= s.soot || s.temperature;
  }
  if (want_density) {
    if (absl::Status st = sim.ReadDensity(&counts_); !st.ok()) return st;
  }
  if (want_particles) {
    if (absl::Status st = sim.ReadParticles(&particles_, &kick_); !st.ok()) return st;
  }
  if (want_metrics) {
    if (absl::Status st = sim.FillMetrics(&frame_metrics_); !st.ok()) return st;
  }
  if (want_fields) {
    if (absl::Status st = sim.ReadCellFields(&soot_kg_m3_, &temperature_c_); !st.ok()) return st;
  }
  Inputs in;
  in.grid = {sim.nx(), sim.ny(), sim.nz(), sim.cell_size_m(), counts_};
  in.particles.bounds = sim.bounds();
  in.particles.x = particles_.x;
  in.particles.y = particles_.y;
  in.particles.z = particles_.z;
  in.particles.heat = particles_.heat;
  in.particles.id = particles_.id;
  in.particles.kick = kick_;
  in.soot_kg_m3 = {sim.nx(), sim.ny(), sim.nz(), sim.cell_size_m(), soot_kg_m3_};
  in.temperature_c = {sim.nx(), sim.ny(), sim.nz(), sim.cell_size_m(), temperature_c_};
  return in;
}

absl::Status FrameHub::Publish(RoomSimulation& sim, int64_t tick_time_unix_us) {
  const uint64_t tick = sim.tick();
  const bool any_due = std::any_of(streams_.begin(), streams_.end(),
                                   [&](const auto& entry) { return Due(*entry.second, tick); });
  if (!any_due) return absl::OkStatus();
  absl::StatusOr<Inputs> inputs = ReadBack(sim);
  if (!inputs.ok()) return inputs.status();
  for (auto& [key, stream] : streams_) {
    if (!Due(*stream, tick)) continue;
    if (absl::Status st = EncodeStream(*stream, sim, *inputs, tick_time_unix_us); !st.ok()) {
      return st;
    }
  }
  return absl::OkStatus();
}

absl::Status FrameHub::EncodeStream(FrameStream& stream, const RoomSimulation& sim,
                                    const Inputs& inputs, int64_t tick_time_unix_us) {
  const FrameSetting& s = stream.setting_;
  const uint64_t tick = sim.tick();
  const auto start = std::chrono::steady_clock::now();
  absl::Status st = FitLevel(stream, sim);
  if (stream.keyframe_wanted_.exchange(false, std::memory_order_relaxed)) {
    stream.encoder_.ForceKeyframe();
  }
  codec::FrameInput input;
  input.room_id = room_id_;
  input.tick = tick;
  input.time_s = sim.time_s();
  input.grid = s.grid ? &inputs.grid : nullptr;
  input.particles = s.particles ? &inputs.particles : nullptr;
  input.metrics = s.metrics ? &frame_metrics_ : nullptr;
  input.soot_kg_m3 = s.soot ? &inputs.soot_kg_m3 : nullptr;
  input.temperature_c = s.temperature ? &inputs.temperature_c : nullptr;
  if (st.ok()) st = stream.encoder_.Encode(input, &frame_);
  if (!st.ok()) {
    return absl::InternalError(absl::StrCat("encoding the frame of tick ", tick, ": ",
                                            st.message()));
  }
  if (s.metrics && frame_.has_particles()) {
    frame_.mutable_metrics()->mutable_particles()->set_sent(frame_.particles().count());
  }
  if (s.HasParts()) FillChoice(stream, frame_.mutable_stream());
  auto shared = std::make_shared<SharedFrame>();
  const size_t size = frame_.ByteSizeLong();
  shared->bytes = grpc::Slice(size);
  frame_.SerializeWithCachedSizesToArray(const_cast<uint8_t*>(shared->bytes.begin()));
  shared->tick = tick;
  const bool has_parts = frame_.has_grid() || frame_.has_particles();  // the fields need no keyframe
  shared->self_contained = frame_.keyframe() || !has_parts;
  shared->keyframe_tick = frame_.has_grid()        ? frame_.grid().keyframe_tick()
                          : frame_.has_particles() ? frame_.particles().keyframe_tick()
                                                   : tick;
  shared->tick_time_unix_us = tick_time_unix_us;
  stream.controller_.Observe(size, sim.time_s() - stream.last_time_s_);
  stream.last_time_s_ = sim.time_s();
  metrics_->frames_encoded.fetch_add(1, std::memory_order_relaxed);
  metrics_->encode_seconds.Observe(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  std::shared_ptr<const SharedFrame> frame = std::move(shared);
  for (const FrameStream::Subscriber& sub : stream.sinks_) sub.sink->Offer(frame);
  return absl::OkStatus();
}

}  // namespace smoke::service
