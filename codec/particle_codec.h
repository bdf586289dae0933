// Particle codec: a room's smoke particles to and from smoke.v1.EncodedParticles (format in
// docs/codec.md, "Particle batch").
//
//   ParticleEncoderOptions options;
//   options.max_position_error_m = 0.01;                // 1 cm: 200 steps over 4 m
//   options.heat_bits = 5;                              // heat error <= 1/62
//   options.budget = 10000;
//   absl::StatusOr<ParticleEncoder> encoder = ParticleEncoder::Create(options);
//   smoke::v1::EncodedParticles msg;
//   RETURN_IF_ERROR(encoder->Encode(input, tick, /*keyframe=*/false, &msg));
//   ParticleDecoder decoder;                          // one per client
//   DecodedParticles batch;
//   RETURN_IF_ERROR(decoder.Decode(msg, &batch));     // batch.x[i], batch.id[i], batch.weight
//
// What is coded. Positions are quantised over the room bounds with `position_bits` per axis, or
// with the fewest steps per axis that meet `max_position_error_m` (error <= half a step, stated
// in the message), heat with `heat_bits` (8: error <= 1/510), soot mass, when given, exactly.
// A keyframe sorts the particles along a Morton curve of their quantised positions and codes
// the gaps between successive curve positions; an in-between frame codes, for every keyframe
// particle still sent, the change of its quantised position (one joint byte for the three axes
// when all are small) and heat since the keyframe (exact integers, so nothing drifts), and the
// particles new since the keyframe as a keyframe would. zstd on top of both. With ids and a
// kick (ParticleInput::kick), a delta's position changes are less the kicks the particle took
// since the keyframe, which any decoder reproduces from the seed and the move counters: what is
// left is the particle's drift, a few lattice steps where the kick alone was ~3 cm a move.
//
// Budget. With a budget, a stable subset is sent (particle_subset.h) and every sent particle
// stands for `weight` = alive / sent particles.
//
// Order and ids. A decoded keyframe lists its particles in curve order; a decoded delta lists
// the keyframe's particles still sent, in keyframe order, then the new ones. With ids (the
// default) `id` is each particle's stable id; without them it is the particle's index in the
// keyframe (new particles: keyframe count + their index among the new ones), which still lets a
// client match particles between a keyframe and its deltas.
//
// Errors (decoder): problems with the bytes are DataLoss naming the field or payload part; a
// format_version other than kParticleFormatVersion is Unimplemented ("particles.format_version:
// 2 is not supported (this decoder reads 3)"); more particles than the decoder's limit is
// ResourceExhausted; a delta whose keyframe the decoder does not hold is FailedPrecondition
// naming the keyframe tick it needs. Decode never reads out of bounds and allocates only within
// its limits, whatever the input.
//
// Allocation: encoders and decoders keep their buffers between calls, so a steady stream
// allocates nothing per frame, let alone per particle, once the buffers have grown.
// Determinism: the same inputs and calls give the same bytes on every run and machine.
// Thread-safety: thread-compatible (one thread at a time per object).
#ifndef SMOKE_CODEC_PARTICLE_CODEC_H_
#define SMOKE_CODEC_PARTICLE_CODEC_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "codec/axis_box.h"
#include "codec/particle_subset.h"
#include "codec/zstd_block.h"
#include "smoke/v1/frame.pb.h"

namespace smoke::codec {

class ByteReader;
class ByteWriter;

// The one format the encoder writes and the decoder reads (docs/codec.md, "Particle batch").
inline constexpr int kParticleFormatVersion = 3;
inline constexpr int kMinPositionBits = 4;
inline constexpr int kMaxPositionBits = 20;
inline constexpr int64_t kMaxParticles = int64_t{1} << 24;  // per batch
inline constexpr double kMaxBoundsM = 1e6;  // |coordinate| of the bounds
inline constexpr double kMaxKickAmplitudeM = 1.0;
// The most kick draws (kept particles x moves since the keyframe) a delta may ask a decoder for;
// an encoder over it codes that delta without the prediction.
inline constexpr uint64_t kMaxKickDraws = uint64_t{1} << 24;

// Particles as the simulation reads them back (Solver::ReadParticles), borrowed for the call.
struct ParticleInput {
  AxisBox bounds;  // the room interior, metres; positions outside are clamped onto it
  absl::Span<const float> x;  // metres, room frame, y up
  absl::Span<const float> y;
  absl::Span<const float> z;
  absl::Span<const float> heat;  // [0, 1]; clamped
  absl::Span<const uint32_t> id;  // stable, unique within the room
  absl::Span<const float> soot_kg;  // soot mass per particle; empty: not sent
  // The turbulent kick the particles take each move (rng/turbulent_kick.h) and the move counter
  // when they were read: with ids, deltas code each particle's move less its kicks since the
  // keyframe. amplitude_m 0: no kick (deltas code the whole move).
  struct Kick {
    uint64_t seed = 0;
    double amplitude_m = 0.0;  // [0, kMaxKickAmplitudeM]
    uint64_t moves = 0;
  } kick;
};

// The kicks summed so far per keyframe particle and axis (in rng::KickUnits), up to move
// `moves`: encoder and decoder state, so that each frame adds only its own moves' draws.
struct KickSums {
  bool valid = false;
  uint64_t seed = 0;
  uint64_t moves = 0;
  std::vector<int64_t> units;
};

struct ParticleEncoderOptions {
  int position_bits = 16;  // per axis, [kMinPositionBits, kMaxPositionBits]
  // > 0: quantise each axis with the fewest steps whose error is <= this (metres), i.e.
  // ceil(extent / (2 max_position_error_m)) steps, instead of 2^position_bits - 1.
  // 0.01 (1 cm) takes 200 steps over 4 m, 7.6 bits, where 8 bits would give 0.78 cm.
  double max_position_error_m = 0.0;
  // Heat quantised to 2^heat_bits - 1 levels over [0, 1], 1..8; error <= 1 / (2 (2^bits - 1)).
  // Fewer than 8 makes the heat changes of in-between frames much cheaper.
  int heat_bits = 8;
  size_t budget = 0;  // most particles per batch; 0: all
  bool include_ids = true;
  int zstd_level = 1;  // fastest, and no larger than higher levels on particles (docs/codec.md)
};

struct DecodedParticles {
  bool keyframe = false;
  uint64_t keyframe_tick = 0;
  AxisBox bounds;
  int position_bits = 0;
  std::array<uint32_t, 3> steps = {0, 0, 0};  // quantisation steps across the bounds per axis
  int heat_bits = 8;
  double max_position_error_m = 0.0;  // as stated by the encoder
  uint64_t alive = 0;  // particles in the room
  double weight = 1.0;  // particles each decoded one stands for
  bool has_ids = false;
  bool has_soot = false;
  uint64_t moves = 0;  // the simulation's move counter at the batch
  std::vector<float> x;  // metres
  std::vector<float> y;
  std::vector<float> z;
  std::vector<float> heat;  // [0, 1], multiples of 1 / (2^heat_bits - 1)
  std::vector<uint32_t> id;  // see "Order and ids" above
  std::vector<float> soot_kg;  // empty unless has_soot

  size_t size() const { return x.size(); }
};

class ParticleEncoder {
 public:
  // InvalidArgument (naming the option) for position_bits outside
  // [kMinPositionBits, kMaxPositionBits], a negative or non-finite max_position_error_m,
  // heat_bits outside [1, 8] or a budget above kMaxParticles.
  static absl::StatusOr<ParticleEncoder> Create(const ParticleEncoderOptions& options);

  // Encodes `input` taken at `tick` into `*out` (overwritten): a keyframe when `keyframe` is
  // true or NeedsKeyframe(input), otherwise a delta against the last keyframe. InvalidArgument
  // ("particles.<field>: ...") when the arrays differ in length (soot_kg may be empty), hold
  // more than 2^32 - 1 particles, the bounds are not min < max within +-kMaxBoundsM or need
  // more than kMaxPositionBits for max_position_error_m, or the kick's amplitude is not in
  // [0, kMaxKickAmplitudeM]; more than
  // kMaxParticles particles to send (no budget) is ResourceExhausted. On error the encoder's
  // keyframe is unchanged.
  absl::Status Encode(const ParticleInput& input, uint64_t tick, bool keyframe,
                      smoke::v1::EncodedParticles* out);

  // Whether the next Encode of `input` must be a keyframe: no keyframe yet, or the bounds or
  // the presence of soot changed since it.
  bool NeedsKeyframe(const ParticleInput& input) const;
  void Reset() { has_keyframe_ = false; }

 private:
  struct SortItem {
    uint64_t morton;
    uint32_t id;
    uint32_t index;  // into the quantised arrays
  };

  struct Lattice {  // the quantisation lattice of a batch
    int bits;  // position_bits as sent
    std::array<uint32_t, 3> steps;  // across the bounds, per axis
    bool per_axis;  // steps from max_position_error_m (sent), not 2^bits - 1
  };

  explicit ParticleEncoder(const ParticleEncoderOptions& options);
  // The stages of Encode (particle_codec.cc), in order. InvalidArgument from LatticeOf when
  // max_position_error_m needs more than kMaxPositionBits over `bounds`.
  absl::StatusOr<Lattice> LatticeOf(const AxisBox& bounds) const;
  void QuantiseSelected(const ParticleInput& input, const std::array<uint32_t, 3>& steps);
  // Appends the "absolute" section for particles `items` (sorted here) of the quantised arrays.
  void WriteAbsolute(std::vector<SortItem>* items, bool has_soot, ByteWriter* w);
  void WriteIds(const SortItem* items, size_t n, ByteWriter* w);
  // Appends a delta's sections; returns whether its residuals are less the kick's prediction.
  bool WriteDelta(const ParticleInput& input, const std::array<uint32_t, 3>& steps, bool has_soot,
                  ByteWriter* w);
  void MatchKeyframe();  // slot_ per keyframe particle; the new particles into items_
  void WriteKeptMask(ByteWriter* w);  // and kept_
  bool PredictKicks(const ParticleInput& input, const std::array<uint32_t, 3>& steps);  // kick_
  std::array<bool, 3> ResidualCodes();  // planes_; per axis whether mode 1 (neighbour) is used
  void WriteJointResiduals(const std::array<bool, 3>& neighbour, ByteWriter* w);
  void WriteHeatChanges(ByteWriter* w);
  void WriteSootChanges(ByteWriter* w);
  void WriteFields(const ParticleInput& input, const Lattice& lattice, uint64_t tick, bool keyframe,
                   bool kick_used, smoke::v1::EncodedParticles* out) const;
  void KeepKeyframe(const ParticleInput& input, uint64_t tick, bool has_soot);

  ParticleEncoderOptions options_;
  ZstdCompressor compressor_;
  ParticleSubset subset_;
  bool has_keyframe_ = false;
  uint64_t keyframe_tick_ = 0;
  AxisBox keyframe_bounds_;
  bool keyframe_soot_ = false;
  uint32_t heat_max_ = 255;  // 2^heat_bits - 1
  // The keyframe as a decoder holds it, in its decoded order.
  std::vector<uint32_t> key_qx_, key_qy_, key_qz_, key_soot_, key_id_;
  std::vector<uint8_t> key_heat_;
  std::vector<uint64_t> key_lookup_;  // (id << 32 | keyframe index), sorted
  // Scratch, reused from call to call.
  std::vector<uint32_t> selected_;
  std::vector<uint32_t> qx_, qy_, qz_, soot_, id_;
  std::vector<uint8_t> heat_;
  std::vector<SortItem> items_;
  uint64_t keyframe_moves_ = 0;
  std::vector<int64_t> slot_;  // per keyframe particle: index of the current particle, or -1
  std::vector<uint32_t> kept_;  // keyframe indices of the kept particles, in order
  std::vector<int64_t> kick_;  // per kept particle and axis: predicted lattice offset
  KickSums kick_sums_;
  std::vector<uint32_t> planes_;
  std::vector<uint8_t> joint_;
  std::vector<uint8_t> heat_codes_;
  std::vector<size_t> ends_;  // stream boundaries in raw_ (zstd_block.h)
  std::string raw_;
};

struct ParticleDecoderLimits {
  int64_t max_particles = kMaxParticles;  // per batch
};

class ParticleDecoder {
 public:
  explicit ParticleDecoder(const ParticleDecoderLimits& limits = {}) : limits_(limits) {}

  // Decodes `msg` into `*out` (its buffers are reused). A keyframe that decodes becomes the
  // decoder's keyframe; deltas leave the decoder's state unchanged. Errors as described at the
  // top; on error `*out` is unspecified and the decoder's keyframe is unchanged.
  absl::Status Decode(const smoke::v1::EncodedParticles& msg, DecodedParticles* out);

  bool has_keyframe() const { return has_keyframe_; }
  uint64_t keyframe_tick() const { return keyframe_tick_; }
  void Reset() { has_keyframe_ = false; }

 private:
  struct Batch {  // a batch's fields, checked
    AxisBox bounds;
    int bits = 0;
    std::array<uint32_t, 3> steps = {0, 0, 0};
    uint32_t heat_bits = 8;
    uint32_t heat_max = 255;
    size_t count = 0;
    bool has_ids = false;
    bool has_soot = false;
  };
  struct DeltaParts {  // a delta's sections before the new particles, borrowed from raw_
    absl::Span<const uint8_t> mask;
    std::array<uint8_t, 3> mode{};
    std::array<uint8_t, 3> width{};
    absl::Span<const uint8_t> joint;
    size_t escaped = 0;
    std::array<absl::Span<const uint8_t>, 3> planes;
    absl::Span<const uint8_t> soot;
  };
  // The stages of Decode (particle_codec.cc), in order; errors as described at the top.
  absl::StatusOr<Batch> ReadBatch(const smoke::v1::EncodedParticles& msg) const;
  absl::Status CheckAgainstKeyframe(const smoke::v1::EncodedParticles& msg, const Batch& b) const;
  // Reads a delta's kept particles into the first `*kept` entries of the quantised arrays.
  absl::Status ReadDelta(ByteReader* r, const smoke::v1::EncodedParticles& msg, const Batch& b,
                         size_t* kept);
  absl::Status PredictKicks(const smoke::v1::EncodedParticles& msg, const Batch& b);  // kick_
  absl::Status ApplyDelta(const DeltaParts& parts, const Batch& b);
  void Dequantise(const smoke::v1::EncodedParticles& msg, const Batch& b,
                  DecodedParticles* out) const;
  void KeepKeyframe(const smoke::v1::EncodedParticles& msg, const Batch& b);

  ParticleDecoderLimits limits_;
  ZstdDecompressor decompressor_;
  bool has_keyframe_ = false;
  uint64_t keyframe_tick_ = 0;
  AxisBox keyframe_bounds_;
  int keyframe_bits_ = 0;
  std::array<uint32_t, 3> keyframe_steps_ = {0, 0, 0};
  uint32_t keyframe_heat_max_ = 0;
  bool keyframe_ids_ = false;
  bool keyframe_soot_ = false;
  uint64_t keyframe_moves_ = 0;
  std::vector<uint32_t> key_qx_, key_qy_, key_qz_, key_soot_, key_id_;
  std::vector<uint8_t> key_heat_;
  std::vector<uint32_t> kept_;  // a delta's kept keyframe indices
  std::vector<int64_t> kick_;  // their predicted lattice offsets, 3 per particle
  KickSums kick_sums_;
  // The batch being decoded, quantised (becomes the keyframe when it is one).
  std::vector<uint32_t> qx_, qy_, qz_, soot_, id_;
  std::vector<uint8_t> heat_;
  std::vector<uint8_t> heat_codes_;  // a delta's heat changes
  std::string raw_;
};

}  // namespace smoke::codec

#endif  // SMOKE_CODEC_PARTICLE_CODEC_H_
