// Frame codec: whole smoke.v1.Frame messages, the unit a subscriber receives. Puts a grid
// encoder and a particle encoder behind one keyframe schedule, and on the client side parses
// untrusted bytes and decodes both parts.
//
//   // Server, once per room and setting (the frame hub), every frame:
//   absl::StatusOr<FrameEncoder> encoder = FrameEncoder::Create(FrameEncoderOptions{});
//   FrameInput input;
//   input.room_id = "r1";
//   input.tick = tick;
//   input.grid = &grid;                                 // GridInput, or null: no grid
//   input.particles = &particles;                       // ParticleInput, or null
//   input.metrics = &metrics;
//   smoke::v1::Frame frame;
//   RETURN_IF_ERROR(encoder->Encode(input, &frame));
//   std::string bytes = frame.SerializeAsString();      // the same bytes to every subscriber
//
//   // Client:
//   FrameDecoder decoder;
//   DecodedFrame decoded;
//   absl::Status s = decoder.Decode(bytes, &decoded);
//   if (absl::IsFailedPrecondition(s)) { /* missed the keyframe: wait for the next one */ }
//
// Keyframe schedule: the first frame, then every keyframe_interval-th frame, is a keyframe (both
// parts), and so is any frame after ForceKeyframe() (a new subscriber) or whose grid geometry,
// particle bounds or soot presence changed. Every other frame is a delta against the last
// keyframe, so a subscriber that misses frames only needs to hold that keyframe. With
// particle_every > 1 the particles skip the frames in between (the grid does not).
//
// Subscribe stream: the server serializes each frame once and sends those bytes to every
// subscriber inside a per-subscriber smoke.v1.SubscribeResponse; EncodeSubscribeEnvelope writes
// the few bytes around them, so the frame is never copied or parsed again:
//
//   SubscribeEnvelope e = EncodeSubscribeEnvelope(bytes.size(), tick_time_unix_us, dropped);
//   // e.header + bytes + e.trailer is the serialized SubscribeResponse
//
// Errors: Encode as the part encoders (grid_codec.h, particle_codec.h). Decode of bytes:
// ResourceExhausted when they exceed the decoder's max_frame_bytes, DataLoss when they do not
// parse as a Frame or the frame's keyframe flag contradicts its parts, then whatever the part
// decoders report (messages start "grid", "particles", "soot_kg_m3" or "temperature_c"). Any byte string gives a frame or a
// Status: never a crash, never a read out of bounds, never an allocation past the limits.
//
// Thread-safety: thread-compatible. Encoders and decoders are not copyable but movable.
#ifndef SMOKE_CODEC_FRAME_CODEC_H_
#define SMOKE_CODEC_FRAME_CODEC_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "codec/field_codec.h"
#include "codec/grid_codec.h"
#include "codec/particle_codec.h"
#include "smoke/v1/frame.pb.h"

namespace smoke::codec {

struct FrameEncoderOptions {
  int keyframe_interval = 10;  // frames from one keyframe to the next, >= 1 (1: all keyframes)
  // Particles go in every particle_every-th frame counted from the last keyframe (keyframes
  // always carry them), >= 1; the frames between carry no particle batch. The particle rate
  // against the grid's, a rung of the bandwidth ladder (codec/stream_level.h).
  int particle_every = 1;
  GridEncoderOptions grid;
  ParticleEncoderOptions particles;
};

// One frame's inputs; the pointers are borrowed for the call and may be null (part absent).
struct FrameInput {
  absl::string_view room_id;
  uint64_t tick = 0;
  double time_s = 0.0;
  const GridInput* grid = nullptr;
  const ParticleInput* particles = nullptr;
  const smoke::v1::FrameMetrics* metrics = nullptr;
  // Per-cell fields over the room's grid (codec/field_codec.h); null: not sent. Each goes in
  // every frame, at the grid's lod.
  const FieldInput* soot_kg_m3 = nullptr;
  const FieldInput* temperature_c = nullptr;
};

class FrameEncoder {
 public:
  // InvalidArgument for keyframe_interval or particle_every < 1, and as GridEncoder /
  // ParticleEncoder::Create.
  static absl::StatusOr<FrameEncoder> Create(const FrameEncoderOptions& options);

  // Overwrites `*out` with the frame of `input`. On error the keyframe schedule is unchanged
  // and the next frame is a keyframe.
  absl::Status Encode(const FrameInput& input, smoke::v1::Frame* out);

  // Makes the next frame a keyframe (a subscriber joined, or one asked for it).
  void ForceKeyframe() { force_keyframe_ = true; }

 private:
  FrameEncoder(const FrameEncoderOptions& options, GridEncoder grid, ParticleEncoder particles,
               FieldEncoder soot, FieldEncoder temperature);

  absl::Status EncodeFields(const FrameInput& input, smoke::v1::Frame* out);

  FrameEncoderOptions options_;
  GridEncoder grid_;
  ParticleEncoder particles_;
  FieldEncoder soot_;
  FieldEncoder temperature_;
  int frames_since_keyframe_ = 0;
  bool force_keyframe_ = true;
};

struct FrameDecoderLimits {
  size_t max_frame_bytes = size_t{64} << 20;  // serialized Frame
  GridDecoderLimits grid;
  ParticleDecoderLimits particles;
  FieldDecoderLimits fields;
};

struct DecodedFrame {
  std::string room_id;
  uint64_t tick = 0;
  double time_s = 0.0;
  bool keyframe = false;
  bool has_grid = false;
  DecodedGrid grid;  // meaningful when has_grid
  bool has_particles = false;
  DecodedParticles particles;  // meaningful when has_particles
  bool has_soot = false;
  DecodedField soot_kg_m3;  // meaningful when has_soot
  bool has_temperature = false;
  DecodedField temperature_c;  // meaningful when has_temperature
  smoke::v1::FrameMetrics metrics;
  // What the server chose to fit the stream's bandwidth budget (absent: a default message).
  smoke::v1::StreamChoice stream;
};

// The bytes a smoke.v1.SubscribeResponse (proto/smoke/v1/service.proto) puts around its frame:
// `header` is field 1's tag and length, `trailer` fields 2 and 3 (tick_time_unix_us and
// dropped_frames), each left out when 0, as proto3 leaves out a scalar at its default.
struct SubscribeEnvelope {
  std::string header;
  std::string trailer;
};

// For a serialized Frame of `frame_bytes` bytes (< 2^31, protobuf's message limit): header +
// the frame's bytes + trailer is exactly the serialization of the SubscribeResponse with that
// frame, `tick_time_unix_us` and `dropped_frames` (the bytes SerializeAsString gives for it).
// Never fails; thread-safe.
SubscribeEnvelope EncodeSubscribeEnvelope(size_t frame_bytes, int64_t tick_time_unix_us,
                                          uint64_t dropped_frames);

class FrameDecoder {
 public:
  explicit FrameDecoder(const FrameDecoderLimits& limits = {})
      : limits_(limits), grid_(limits.grid), particles_(limits.particles), fields_(limits.fields) {}

  // Parses `bytes` as a serialized smoke.v1.Frame and decodes it into `*out` (buffers reused).
  absl::Status Decode(absl::string_view bytes, DecodedFrame* out);
  // Decodes an already parsed frame.
  absl::Status Decode(const smoke::v1::Frame& frame, DecodedFrame* out);

  const GridDecoder& grid_decoder() const { return grid_; }
  const ParticleDecoder& particle_decoder() const { return particles_; }

 private:
  FrameDecoderLimits limits_;
  GridDecoder grid_;
  ParticleDecoder particles_;
  FieldDecoder fields_;
  smoke::v1::Frame frame_;  // parse buffer
};

}  // namespace smoke::codec

#endif  // SMOKE_CODEC_FRAME_CODEC_H_
