// Field codec: a scalar field on the room's grid (soot density in kg/m^3, temperature in
// degrees Celsius) quantised linearly between stated bounds, for engines that render what the
// smoke is rather than where the particles are (docs/codec.md, "Scalar fields").
//
//   absl::StatusOr<FieldEncoder> encoder = FieldEncoder::Create(SootFieldOptions(/*lod=*/0));
//   FieldInput in{nx, ny, nz, cell_size_m, soot_kg_m3};    // x fastest, then y, then z
//   smoke::v1::EncodedField message;
//   RETURN_IF_ERROR(encoder->Encode(in, &message));
//
//   FieldDecoder decoder;
//   DecodedField field;
//   RETURN_IF_ERROR(decoder.Decode(message, &field));      // field.values: coded cells, floats
//
// Every field decodes on its own (no keyframes, no deltas): a field costs the same in every
// frame, and a client that missed frames needs nothing from them. A coded cell (lod as the
// density grid: the mean of the f^3 grid cells it covers, f = 2^lod) decodes within
// max_abs_error = (max - min) / (2 (2^bits - 1)) of its true value when that lies inside
// [min, max]; values outside are clamped to the bounds first (NaN to min).
//
// Errors: Create InvalidArgument for bounds that are not finite or not min < max, bits other
// than 8 or 16, lod outside [0, 2]; Encode InvalidArgument for dimensions that do not match the
// values. Decode: Unimplemented for a format_version other than kFieldFormatVersion, DataLoss for
// a field out of range or a payload that is corrupt, truncated or has trailing bytes,
// ResourceExhausted beyond FieldDecoderLimits. Never a crash, whatever the bytes.
//
// Thread-safety: thread-compatible; Encode and Decode keep no state between calls but their
// scratch buffers. Movable, not copyable.
#ifndef SMOKE_CODEC_FIELD_CODEC_H_
#define SMOKE_CODEC_FIELD_CODEC_H_

#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "codec/zstd_block.h"
#include "smoke/v1/frame.pb.h"

namespace smoke::codec {

inline constexpr uint32_t kFieldFormatVersion = 1;

// The server's bounds (also in proto/smoke/v1/frame.proto): soot density 0..0.05 kg/m^3 (a
// dense smoke layer holds about 1e-3; visibility falls below 1 m near 1e-3), temperature
// -20..1180 degrees C (past flashover); 16 bits: steps of 7.6e-7 kg/m^3 and 0.018 C.
inline constexpr double kSootMaxKgM3 = 0.05;
inline constexpr double kTemperatureMinC = -20.0;
inline constexpr double kTemperatureMaxC = 1180.0;

struct FieldEncoderOptions {
  double min = 0.0;  // stated bounds, in the field's unit
  double max = 1.0;
  int bits = 16;  // 8 or 16
  int lod = 0;  // 0, 1 (2x) or 2 (4x downsampled), as the density grid
  int zstd_level = 1;
};

FieldEncoderOptions SootFieldOptions(int lod);
FieldEncoderOptions TemperatureFieldOptions(int lod);

// One field's values over the room's interior grid, x fastest; borrowed for the call.
struct FieldInput {
  int nx = 0;
  int ny = 0;
  int nz = 0;
  double cell_size_m = 0.0;  // edge of one grid cell, > 0
  absl::Span<const float> values;
};

class FieldEncoder {
 public:
  static absl::StatusOr<FieldEncoder> Create(const FieldEncoderOptions& options);
  // Overwrites `*out`.
  absl::Status Encode(const FieldInput& input, smoke::v1::EncodedField* out);

 private:
  explicit FieldEncoder(const FieldEncoderOptions& options)
      : options_(options), zstd_(options.zstd_level) {}
  FieldEncoderOptions options_;
  ZstdCompressor zstd_;
  std::vector<float> coded_;  // scratch: the coded cells' means
  std::vector<uint16_t> codes_;  // scratch
  std::string raw_;  // scratch
};

struct FieldDecoderLimits {
  int64_t max_cells = int64_t{1} << 24;  // nx * ny * nz
  int max_dimension = 4096;
};

struct DecodedField {
  int nx = 0, ny = 0, nz = 0;  // the room's full-resolution grid
  double cell_size_m = 0.0;  // of that grid; a coded cell's edge is cell_size_m * 2^lod
  int lod = 0;
  std::array<int, 3> size = {0, 0, 0};  // coded cells per axis: ceil(n / 2^lod)
  double min = 0.0;
  double max = 0.0;
  int bits = 0;
  double max_abs_error = 0.0;  // for true values inside [min, max]
  std::vector<float> values;  // coded cells, x fastest; in the field's unit
};

class FieldDecoder {
 public:
  explicit FieldDecoder(const FieldDecoderLimits& limits = {}) : limits_(limits) {}
  // `what` names the field in error messages ("soot_kg_m3").
  absl::Status Decode(const smoke::v1::EncodedField& in, const char* what, DecodedField* out);

 private:
  FieldDecoderLimits limits_;
  ZstdDecompressor zstd_;
  std::string raw_;  // decompressed payload, reused
};

}  // namespace smoke::codec

#endif  // SMOKE_CODEC_FIELD_CODEC_H_
