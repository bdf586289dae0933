// Grid codec: the room's particle-count grid to and from smoke.v1.EncodedGrid (format in
// docs/codec.md, "Density grid").
//
//   GridEncoderOptions options;
//   options.lod = 1;                                    // 2x downsampled
//   absl::StatusOr<GridEncoder> encoder = GridEncoder::Create(options);
//   smoke::v1::EncodedGrid msg;
//   RETURN_IF_ERROR(encoder->Encode(grid_input, tick, /*keyframe=*/tick % 20 == 0, &msg));
//   ...                                                 // the same msg goes to every client
//   GridDecoder decoder;                                // one per client
//   DecodedGrid grid;
//   RETURN_IF_ERROR(decoder.Decode(msg, &grid));        // grid.Density(i, j, k)
//
// What is coded. The grid is cut into 8x8x8-cell bricks. At level of detail `lod` a coded cell
// is the sum of the 2^lod cubed grid cells it covers; only a region of interest (a box) may be
// coded. Each brick is skipped (all zero in a keyframe, unchanged from the keyframe in a delta)
// or quantised on its own with a step chosen from the error bound (values decode to the centre
// of their quantisation bin: an even step gives half-integers), then zstd on top.
//
// Error bound. For every coded cell, |decoded density - true density| <= e particles per cell,
// e = max(max_abs_error, max_error_fraction * the largest density of the coded grid), and every
// EncodedGrid states the bound it achieves (<= e) in max_abs_error. With e < 1 / (2 x the cells a
// coded cell covers) the grid is exact; from 1/2 particle per cell on, pairs of counts share a
// value. Deltas are taken against the keyframe *as decoded*, so errors
// never accumulate along a delta chain.
//
// Keyframes. A keyframe decodes on its own; every other frame is a delta against the last
// keyframe, so a client that misses frames decodes the next one as long as it holds that
// keyframe. The encoder emits a keyframe when asked, when it has none, and when the geometry
// (dimensions, lod, region of interest) changed since its keyframe.
//
// Errors (decoder): every problem with the bytes is DataLoss and names the field or the payload
// part ("grid.lod: ...", "grid payload: brick 3: ..."); a format_version other than
// kGridFormatVersion is Unimplemented ("grid.format_version: 1 is not supported (this decoder
// reads 2)"); a grid larger than the decoder's limits is ResourceExhausted; a delta whose
// keyframe the decoder does not hold is FailedPrecondition naming the keyframe tick it needs.
// Decode never reads out of bounds and allocates only within its limits, whatever the input.
//
// Determinism: the same inputs and calls give the same bytes on every run and machine.
// Thread-safety: encoders and decoders are thread-compatible (one thread at a time each); an
// EncodedGrid may be decoded by any number of decoders concurrently.
#ifndef SMOKE_CODEC_GRID_CODEC_H_
#define SMOKE_CODEC_GRID_CODEC_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "codec/axis_box.h"
#include "codec/zstd_block.h"
#include "smoke/v1/frame.pb.h"

namespace smoke::codec {

class ByteReader;

// The one format the encoder writes and the decoder reads (docs/codec.md, "Density grid").
inline constexpr int kGridFormatVersion = 2;
inline constexpr int kBrickSize = 8;  // coded cells per brick edge
inline constexpr int kMaxLod = 2;  // 4x downsampling
inline constexpr int kMaxGridDim = 4096;  // cells per axis
inline constexpr int64_t kMaxGridCells = int64_t{1} << 24;  // 16,777,216 full-resolution cells

// A density grid as the simulation reads it back (Solver::ReadDensity).
struct GridInput {
  int nx = 0;
  int ny = 0;
  int nz = 0;
  double cell_size_m = 0.0;
  // Particles per cell, nx * ny * nz values, x fastest, then y, then z; borrowed for the call.
  absl::Span<const uint32_t> counts;
};

struct GridEncoderOptions {
  int lod = 0;  // 0, 1 (2x) or 2 (4x downsampled)
  // Region of interest in metres: the coded cells that overlap it are sent. Unset: all.
  std::optional<AxisBox> roi_m;
  // The error bound e (see above): max(max_abs_error, max_error_fraction * largest density).
  double max_error_fraction = 1.0 / 255.0;
  double max_abs_error = 0.0;  // particles per cell
  int zstd_level = 1;  // fastest; 19 makes grids ~10% smaller, encoding 7x slower (docs/codec.md)
};

// Where a decoded grid lies: the full grid, the level of detail and the coded box.
struct GridGeometry {
  int nx = 0;
  int ny = 0;
  int nz = 0;
  double cell_size_m = 0.0;
  int lod = 0;
  std::array<int, 3> origin = {0, 0, 0};  // of the region of interest, in coded cells
  std::array<int, 3> size = {0, 0, 0};  // coded cells per axis

  int factor() const { return 1 << lod; }  // grid cells per coded cell edge
  int64_t coded_cells() const { return int64_t{size[0]} * size[1] * size[2]; }
  // Grid cells that coded cell (i, j, k) of the region covers (fewer than factor^3 at the far
  // walls when a dimension is not a multiple of factor()).
  int CellsCovered(int i, int j, int k) const;
  friend bool operator==(const GridGeometry&, const GridGeometry&) = default;
};

struct DecodedGrid {
  GridGeometry geometry;
  bool keyframe = false;
  uint64_t keyframe_tick = 0;
  double max_abs_error = 0.0;  // the bound the encoder stated, particles per cell
  // Particles in each coded cell of the region, geometry.size[0] fastest, then [1], then [2]:
  // multiples of 1/2 (a quantisation bin's centre), exact as floats up to 2^23 particles.
  std::vector<float> values;

  // Density in particles per grid cell of coded cell (i, j, k) of the region.
  float Density(int i, int j, int k) const;
  // All densities, in the order of `values`; `out` is resized and reused.
  void FillDensity(std::vector<float>* out) const;
};

class GridEncoder {
 public:
  // InvalidArgument (naming the option) for a lod outside [0, kMaxLod], a negative or non-finite
  // error option, or a region of interest that is not finite with min < max on every axis.
  static absl::StatusOr<GridEncoder> Create(const GridEncoderOptions& options);

  // Encodes `input` taken at `tick` into `*out` (overwritten): a keyframe when `keyframe` is
  // true or NeedsKeyframe(input), otherwise a delta against the last keyframe. InvalidArgument
  // ("grid.<field>: ...") when the dimensions are not positive, exceed kMaxGridDim or
  // kMaxGridCells, or disagree with counts.size(), when the cell size is not finite and positive,
  // when the region of interest covers no cell, or when a coded cell would hold more than
  // 2^32 - 1 particles. On error the encoder's keyframe is unchanged.
  absl::Status Encode(const GridInput& input, uint64_t tick, bool keyframe,
                      smoke::v1::EncodedGrid* out);

  // Whether the next Encode of `input` must be a keyframe (no keyframe yet, or the geometry
  // changed). False for an invalid input (Encode reports it).
  bool NeedsKeyframe(const GridInput& input) const;
  // Forgets the keyframe: the next Encode is a keyframe.
  void Reset() { has_keyframe_ = false; }

 private:
  explicit GridEncoder(const GridEncoderOptions& options);
  absl::StatusOr<GridGeometry> GeometryOf(const GridInput& input) const;
  // Quantisation stage: fills coded_bricks_, mask_, q_ (and recon_ for a keyframe) for the coded
  // values in values_ and the error bound e; returns the bound achieved.
  double QuantiseBricks(const GridGeometry& g, double e, bool keyframe);
  // Payload stage: raw_ and its stream ends from coded_bricks_, mask_ and q_.
  void WritePayload();

  GridEncoderOptions options_;
  ZstdCompressor compressor_;
  bool has_keyframe_ = false;
  uint64_t keyframe_tick_ = 0;
  GridGeometry keyframe_geometry_;
  std::vector<uint64_t> keyframe_values_;  // the keyframe as a decoder holds it, half particles
  struct CodedBrick {  // one brick of the payload being written
    int64_t index;  // in brick order
    size_t q_offset;  // of its values in q_
    int cells;
    uint8_t mode;
    uint8_t width;
    uint64_t step;
    uint64_t lo;
  };
  // Scratch, reused from call to call.
  std::vector<CodedBrick> coded_bricks_;
  std::vector<uint8_t> mask_;
  std::vector<uint32_t> values_;
  std::vector<uint64_t> recon_;  // half particles
  std::vector<uint64_t> q_;
  std::vector<uint8_t> pair_codes_;
  std::vector<size_t> ends_;  // stream boundaries in raw_ (zstd_block.h)
  std::string raw_;
};

struct GridDecoderLimits {
  int64_t max_grid_cells = kMaxGridCells;  // full-resolution cells (nx * ny * nz)
};

class GridDecoder {
 public:
  explicit GridDecoder(const GridDecoderLimits& limits = {}) : limits_(limits) {}

  // Decodes `msg` into `*out` (its buffers are reused). A keyframe that decodes becomes the
  // decoder's keyframe; deltas leave the decoder's state unchanged. Errors as described at the
  // top; on error `*out` is unspecified and the decoder's keyframe is unchanged.
  absl::Status Decode(const smoke::v1::EncodedGrid& msg, DecodedGrid* out);

  bool has_keyframe() const { return has_keyframe_; }
  uint64_t keyframe_tick() const { return keyframe_tick_; }
  void Reset() { has_keyframe_ = false; }

 private:
  struct Brick {  // one coded brick of the payload being decoded
    int index;  // in brick order
    uint8_t mode;  // 0: intra, 1: residual against the keyframe
    uint8_t width;  // bytes per quantised value
    uint64_t step;
    uint64_t lo;
    int cells;
  };
  // FailedPrecondition or DataLoss when delta `msg` of geometry `g` does not fit the keyframe.
  absl::Status CheckAgainstKeyframe(const smoke::v1::EncodedGrid& msg, const GridGeometry& g) const;
  // Reads the headers of the bricks `mask` marks into bricks_; counts the cells in the pair
  // bytes and the bytes in the value planes.
  absl::Status ReadBrickHeaders(ByteReader* r, const GridGeometry& g, bool keyframe,
                                absl::Span<const uint8_t> mask, size_t* paired_cells,
                                size_t* plane_bytes);
  // halves_ from zeros (keyframe) or the keyframe, bricks_, pairs_ and the value planes.
  void ReconstructBricks(const GridGeometry& g, bool keyframe, const uint8_t* planes);
  GridDecoderLimits limits_;
  ZstdDecompressor decompressor_;
  bool has_keyframe_ = false;
  uint64_t keyframe_tick_ = 0;
  GridGeometry keyframe_geometry_;
  std::vector<uint64_t> keyframe_values_;  // half particles
  std::vector<uint64_t> halves_;  // the grid being decoded, half particles
  std::vector<uint8_t> pairs_;  // values of the one-byte bricks
  std::string raw_;
  std::vector<Brick> bricks_;
};

}  // namespace smoke::codec

#endif  // SMOKE_CODEC_GRID_CODEC_H_
