#include "codec/frame_codec.h"

#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/wire_format_lite.h"
#include "smoke/v1/service.pb.h"

namespace smoke::codec {
namespace {

const char* Bool(bool b) { return b ? "true" : "false"; }

// Appends field `field`'s tag of wire type `type` and `value` as a varint to `out`.
void PutTagAndVarint(int field, google::protobuf::internal::WireFormatLite::WireType type,
                     uint64_t value, std::string* out) {
  using google::protobuf::internal::WireFormatLite;
  using google::protobuf::io::CodedOutputStream;
  uint8_t buffer[5 + 10];  // a tag (at most 5 bytes) and a 64-bit varint (at most 10)
  uint8_t* end = CodedOutputStream::WriteTagToArray(WireFormatLite::MakeTag(field, type), buffer);
  end = CodedOutputStream::WriteVarint64ToArray(value, end);
  out->append(reinterpret_cast<const char*>(buffer), static_cast<size_t>(end - buffer));
}

}  // namespace

absl::StatusOr<FrameEncoder> FrameEncoder::Create(const FrameEncoderOptions& options) {
  if (options.keyframe_interval < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "frame options.keyframe_interval: ", options.keyframe_interval, " is not >= 1"));
  }
  if (options.particle_every < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "frame options.particle_every: ", options.particle_every, " is not >= 1"));
  }
  absl::StatusOr<GridEncoder> grid = GridEncoder::Create(options.grid);
  if (!grid.ok()) return grid.status();
  absl::StatusOr<ParticleEncoder> particles = ParticleEncoder::Create(options.particles);
  if (!particles.ok()) return particles.status();
  absl::StatusOr<FieldEncoder> soot = FieldEncoder::Create(SootFieldOptions(options.grid.lod));
  if (!soot.ok()) return soot.status();
  absl::StatusOr<FieldEncoder> temperature =
      FieldEncoder::Create(TemperatureFieldOptions(options.grid.lod));
  if (!temperature.ok()) return temperature.status();
  return FrameEncoder(options, std::move(*grid), std::move(*particles), std::move(*soot),
                      std::move(*temperature));
}

FrameEncoder::FrameEncoder(const FrameEncoderOptions& options, GridEncoder grid,
                           ParticleEncoder particles, FieldEncoder soot, FieldEncoder temperature)
    : options_(options),
      grid_(std::move(grid)),
      particles_(std::move(particles)),
      soot_(std::move(soot)),
      temperature_(std::move(temperature)) {}

absl::Status FrameEncoder::EncodeFields(const FrameInput& input, smoke::v1::Frame* out) {
  if (input.soot_kg_m3 != nullptr) {
    if (absl::Status s = soot_.Encode(*input.soot_kg_m3, out->mutable_soot_kg_m3()); !s.ok()) {
      return s;
    }
  }
  if (input.temperature_c != nullptr) {
    return temperature_.Encode(*input.temperature_c, out->mutable_temperature_c());
  }
  return absl::OkStatus();
}

absl::Status FrameEncoder::Encode(const FrameInput& input, smoke::v1::Frame* out) {
  const bool keyframe = force_keyframe_ ||
                        frames_since_keyframe_ + 1 >= options_.keyframe_interval ||
                        (input.grid != nullptr && grid_.NeedsKeyframe(*input.grid)) ||
                        (input.particles != nullptr && particles_.NeedsKeyframe(*input.particles));
  out->Clear();
  out->set_room_id(std::string(input.room_id));
  out->set_tick(input.tick);
  out->set_time_s(input.time_s);
  out->set_keyframe(keyframe);
  const int index = keyframe ? 0 : frames_since_keyframe_ + 1;  // frames since the keyframe
  const bool with_particles = input.particles != nullptr && index % options_.particle_every == 0;
  absl::Status s;
  if (input.grid != nullptr) {
    s = grid_.Encode(*input.grid, input.tick, keyframe, out->mutable_grid());
  }
  if (s.ok() && with_particles) {
    s = particles_.Encode(*input.particles, input.tick, keyframe, out->mutable_particles());
  }
  if (s.ok()) s = EncodeFields(input, out);
  if (!s.ok()) {
    force_keyframe_ = true;
    return s;
  }
  if (input.metrics != nullptr) *out->mutable_metrics() = *input.metrics;
  force_keyframe_ = false;
  frames_since_keyframe_ = index;
  return absl::OkStatus();
}

SubscribeEnvelope EncodeSubscribeEnvelope(size_t frame_bytes, int64_t tick_time_unix_us,
                                          uint64_t dropped_frames) {
  using google::protobuf::internal::WireFormatLite;
  using smoke::v1::SubscribeResponse;
  SubscribeEnvelope envelope;
  PutTagAndVarint(SubscribeResponse::kFrameFieldNumber, WireFormatLite::WIRETYPE_LENGTH_DELIMITED,
                  frame_bytes, &envelope.header);
  if (tick_time_unix_us != 0) {  // int64: a negative value is its 64-bit two's complement
    PutTagAndVarint(SubscribeResponse::kTickTimeUnixUsFieldNumber, WireFormatLite::WIRETYPE_VARINT,
                    static_cast<uint64_t>(tick_time_unix_us), &envelope.trailer);
  }
  if (dropped_frames != 0) {
    PutTagAndVarint(SubscribeResponse::kDroppedFramesFieldNumber, WireFormatLite::WIRETYPE_VARINT,
                    dropped_frames, &envelope.trailer);
  }
  return envelope;
}

absl::Status FrameDecoder::Decode(absl::string_view bytes, DecodedFrame* out) {
  const size_t limit =
      std::min(limits_.max_frame_bytes, static_cast<size_t>(std::numeric_limits<int>::max()));
  if (bytes.size() > limit) {
    return absl::ResourceExhaustedError(
        absl::StrCat("frame: ", bytes.size(), " bytes exceed this decoder's limit of ", limit));
  }
  if (!frame_.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return absl::DataLossError("frame: the bytes do not parse as a smoke.v1.Frame");
  }
  return Decode(frame_, out);
}

absl::Status FrameDecoder::Decode(const smoke::v1::Frame& frame, DecodedFrame* out) {
  if (frame.has_grid() && frame.grid().keyframe() != frame.keyframe()) {
    return absl::DataLossError(absl::StrCat("frame.keyframe: ", Bool(frame.keyframe()),
                                            " but grid.keyframe is ",
                                            Bool(frame.grid().keyframe())));
  }
  if (frame.has_particles() && frame.particles().keyframe() != frame.keyframe()) {
    return absl::DataLossError(absl::StrCat("frame.keyframe: ", Bool(frame.keyframe()),
                                            " but particles.keyframe is ",
                                            Bool(frame.particles().keyframe())));
  }
  out->has_grid = frame.has_grid();
  if (out->has_grid) {
    absl::Status s = grid_.Decode(frame.grid(), &out->grid);
    if (!s.ok()) return s;
  }
  out->has_particles = frame.has_particles();
  if (out->has_particles) {
    absl::Status s = particles_.Decode(frame.particles(), &out->particles);
    if (!s.ok()) return s;
  }
  out->has_soot = frame.has_soot_kg_m3();
  if (out->has_soot) {
    absl::Status s = fields_.Decode(frame.soot_kg_m3(), "soot_kg_m3", &out->soot_kg_m3);
    if (!s.ok()) return s;
  }
  out->has_temperature = frame.has_temperature_c();
  if (out->has_temperature) {
    absl::Status s = fields_.Decode(frame.temperature_c(), "temperature_c", &out->temperature_c);
    if (!s.ok()) return s;
  }
  out->room_id = frame.room_id();
  out->tick = frame.tick();
  out->time_s = frame.time_s();
  out->keyframe = frame.keyframe();
  out->metrics = frame.metrics();
  out->stream = frame.stream();
  return absl::OkStatus();
}

}  // namespace smoke::codec
