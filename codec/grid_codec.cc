#include "codec/grid_codec.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "codec/byte_io.h"

namespace smoke::codec {
namespace {

// Raw payload layout (docs/codec.md):
//   mask     ceil(bricks / 8) bytes; bit (b % 8) of byte (b / 8) set: brick b is coded
//   headers  per coded brick: u8 (mode << 4 | width), varint step, varint lo (intra only)
//   pairs    the values of the width-1 bricks, in brick order, as pair bytes (byte_io.h)
//   planes   for p in [0, 5): for each coded brick with width > p and > 1: byte p of each cell's
//            value
constexpr uint8_t kModeIntra = 0;
constexpr uint8_t kModeResidual = 1;
constexpr int kMaxValueWidth = 5;  // residual codes of 34-bit differences
constexpr uint64_t kMaxValue = std::numeric_limits<uint32_t>::max();
// Reconstructions are kept in half particles (bins of an even step decode to half-integers).
constexpr uint64_t kMaxHalves = 2 * kMaxValue;
constexpr uint64_t kMaxResidualStep = (uint64_t{1} << 33) - 1;  // in half particles
constexpr size_t kMaxBrickHeaderBytes = 1 + 5 + 5;

int CeilDiv(int a, int b) { return (a + b - 1) / b; }

int64_t FloorDiv(int64_t a, int64_t b) {  // b > 0
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

int BitLength(uint64_t v) { return 64 - std::countl_zero(v); }

// Intra: lo + q step particles plus step - 1 half particles (the centre of the step's bin),
// saturating. 1 <= step <= 2^32 - 1, lo <= 2^32 - 1. In half particles.
uint64_t IntraHalves(uint64_t q, uint64_t step, uint64_t lo) {
  if (q > kMaxValue) return kMaxHalves;
  const uint64_t v = std::min(lo + q * step, kMaxValue);
  return std::min(2 * v + (step - 1), kMaxHalves);
}

// Residual: ref + rq step (all in half particles), clamped to [0, kMaxHalves]. ref <= kMaxHalves,
// 1 <= step <= kMaxResidualStep.
uint64_t ResidualHalves(uint64_t ref, int64_t rq, uint64_t step) {
  if (rq >= 0) {
    const uint64_t m = static_cast<uint64_t>(rq);
    if (m > kMaxHalves / step) return kMaxHalves;
    return std::min(ref + m * step, kMaxHalves);
  }
  const uint64_t m = static_cast<uint64_t>(-(rq + 1)) + 1;
  if (m > kMaxHalves / step) return 0;
  const uint64_t d = m * step;
  return d >= ref ? 0 : ref - d;
}

struct BrickGrid {
  std::array<int, 3> n;  // bricks per axis
  int64_t count() const { return int64_t{n[0]} * n[1] * n[2]; }
};

BrickGrid BricksOf(const GridGeometry& g) {
  return {{CeilDiv(g.size[0], kBrickSize), CeilDiv(g.size[1], kBrickSize),
           CeilDiv(g.size[2], kBrickSize)}};
}

// The region-local cell box of brick `b`.
struct BrickBox {
  std::array<int, 3> lo;
  std::array<int, 3> hi;
  int cells() const { return (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]); }
};

BrickBox BoxOf(const GridGeometry& g, const BrickGrid& bg, int64_t b) {
  const int bx = static_cast<int>(b % bg.n[0]);
  const int by = static_cast<int>((b / bg.n[0]) % bg.n[1]);
  const int bz = static_cast<int>(b / (int64_t{bg.n[0]} * bg.n[1]));
  BrickBox box;
  const std::array<int, 3> c = {bx, by, bz};
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = c[a] * kBrickSize;
    box.hi[a] = std::min(box.lo[a] + kBrickSize, g.size[a]);
  }
  return box;
}

// Calls f(region index) for every cell of `box`, x fastest.
template <typename F>
void ForEachCell(const GridGeometry& g, const BrickBox& box, F&& f) {
  for (int k = box.lo[2]; k < box.hi[2]; ++k) {
    for (int j = box.lo[1]; j < box.hi[1]; ++j) {
      const int64_t row = (int64_t{k} * g.size[1] + j) * g.size[0];
      for (int i = box.lo[0]; i < box.hi[0]; ++i) f(static_cast<size_t>(row + i));
    }
  }
}

absl::Status GridDataLoss(absl::string_view what) {
  return absl::DataLossError(absl::StrCat("grid payload: ", what));
}

}  // namespace

int GridGeometry::CellsCovered(int i, int j, int k) const {
  const int f = factor();
  const std::array<int, 3> n3 = {nx, ny, nz};
  const std::array<int, 3> c = {i, j, k};
  int cells = 1;
  for (int a = 0; a < 3; ++a) cells *= std::min(f, n3[a] - (origin[a] + c[a]) * f);
  return cells;
}

float DecodedGrid::Density(int i, int j, int k) const {
  const size_t idx =
      static_cast<size_t>((int64_t{k} * geometry.size[1] + j) * geometry.size[0] + i);
  return values[idx] / static_cast<float>(geometry.CellsCovered(i, j, k));
}

void DecodedGrid::FillDensity(std::vector<float>* out) const {
  out->resize(values.size());
  size_t idx = 0;
  for (int k = 0; k < geometry.size[2]; ++k) {
    for (int j = 0; j < geometry.size[1]; ++j) {
      for (int i = 0; i < geometry.size[0]; ++i, ++idx) {
        const float v = values[idx];
        (*out)[idx] =
            geometry.lod == 0 ? v : v / static_cast<float>(geometry.CellsCovered(i, j, k));
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Encoder: a pipeline of stages.
//   1. lattice       SumCodedCells: the coded cells of the region at the level of detail
//   2. quantisation  QuantiseBricks: each brick's tolerance, then the brick skipped, intra, or
//                    residual against the keyframe (QuantiseKeyBrick, QuantiseDeltaBrick)
//   3. payload       WritePayload: mask, brick headers, pair bytes, value planes
//   4. header        WriteGridFields: the message's fields
//   5. entropy       zstd, one block per payload stream (zstd_block.h)

absl::StatusOr<GridEncoder> GridEncoder::Create(const GridEncoderOptions& options) {
  if (options.lod < 0 || options.lod > kMaxLod) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid options.lod: ", options.lod, " is not in [0, ", kMaxLod, "]"));
  }
  if (!std::isfinite(options.max_error_fraction) || options.max_error_fraction < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid options.max_error_fraction: ", options.max_error_fraction,
                     " is not finite and >= 0"));
  }
  if (!std::isfinite(options.max_abs_error) || options.max_abs_error < 0.0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "grid options.max_abs_error: ", options.max_abs_error, " is not finite and >= 0"));
  }
  if (options.roi_m.has_value()) {
    for (int a = 0; a < 3; ++a) {
      const double lo = options.roi_m->min_m[static_cast<size_t>(a)];
      const double hi = options.roi_m->max_m[static_cast<size_t>(a)];
      if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
        return absl::InvalidArgumentError(absl::StrCat("grid options.roi_m: axis ", a, ": [", lo,
                                                       ", ", hi, "] is not finite with min < max"));
      }
    }
  }
  return GridEncoder(options);
}

GridEncoder::GridEncoder(const GridEncoderOptions& options)
    : options_(options), compressor_(options.zstd_level) {}

absl::StatusOr<GridGeometry> GridEncoder::GeometryOf(const GridInput& input) const {
  const std::array<int, 3> n = {input.nx, input.ny, input.nz};
  static constexpr const char* kNames[3] = {"nx", "ny", "nz"};
  for (int a = 0; a < 3; ++a) {
    if (n[static_cast<size_t>(a)] < 1 || n[static_cast<size_t>(a)] > kMaxGridDim) {
      return absl::InvalidArgumentError(absl::StrCat("grid.", kNames[a], ": ",
                                                     n[static_cast<size_t>(a)], " is not in [1, ",
                                                     kMaxGridDim, "]"));
    }
  }
  const int64_t cells = int64_t{input.nx} * input.ny * input.nz;
  if (cells > kMaxGridCells) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid: ", cells, " cells exceed the limit of ", kMaxGridCells));
  }
  if (static_cast<int64_t>(input.counts.size()) != cells) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid.counts: ", input.counts.size(), " values for ", cells, " cells"));
  }
  if (!std::isfinite(input.cell_size_m) || !(input.cell_size_m > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid.cell_size_m: ", input.cell_size_m, " is not finite and > 0"));
  }
  GridGeometry g;
  g.nx = input.nx;
  g.ny = input.ny;
  g.nz = input.nz;
  g.cell_size_m = input.cell_size_m;
  g.lod = options_.lod;
  const int f = g.factor();
  for (size_t a = 0; a < 3; ++a) {
    const int coded = CeilDiv(n[a], f);
    int lo = 0;
    int hi = coded;
    if (options_.roi_m.has_value()) {
      // Grid cells overlapping [min, max), then the coded cells holding them.
      const double c0 = std::floor(options_.roi_m->min_m[a] / input.cell_size_m);
      const double c1 = std::ceil(options_.roi_m->max_m[a] / input.cell_size_m);
      const int i0 = static_cast<int>(std::clamp(c0, 0.0, static_cast<double>(n[a])));
      const int i1 = static_cast<int>(std::clamp(c1, 0.0, static_cast<double>(n[a])));
      if (i1 <= i0) {
        return absl::InvalidArgumentError(
            absl::StrCat("grid options.roi_m: axis ", a, " covers no cell of the grid"));
      }
      lo = i0 / f;
      hi = CeilDiv(i1, f);
    }
    g.origin[a] = lo;
    g.size[a] = hi - lo;
  }
  return g;
}

bool GridEncoder::NeedsKeyframe(const GridInput& input) const {
  absl::StatusOr<GridGeometry> g = GeometryOf(input);
  if (!g.ok()) return false;
  return !has_keyframe_ || !(*g == keyframe_geometry_);
}

namespace {

// Lattice stage: the coded values, each the sum of the f^3 grid cells it covers, into `values`
// (region order), and the largest density (particles per grid cell) among them.
// InvalidArgument for a coded cell beyond 2^32 - 1 particles.
absl::Status SumCodedCells(const GridInput& input, const GridGeometry& g,
                           std::vector<uint32_t>* values, double* max_density) {
  const int f = g.factor();
  values->resize(static_cast<size_t>(g.coded_cells()));
  *max_density = 0.0;
  size_t idx = 0;
  for (int k = 0; k < g.size[2]; ++k) {
    for (int j = 0; j < g.size[1]; ++j) {
      for (int i = 0; i < g.size[0]; ++i, ++idx) {
        const int x0 = (g.origin[0] + i) * f;
        const int y0 = (g.origin[1] + j) * f;
        const int z0 = (g.origin[2] + k) * f;
        const int x1 = std::min(x0 + f, g.nx);
        const int y1 = std::min(y0 + f, g.ny);
        const int z1 = std::min(z0 + f, g.nz);
        uint64_t sum = 0;
        for (int z = z0; z < z1; ++z) {
          for (int y = y0; y < y1; ++y) {
            const size_t row = static_cast<size_t>((int64_t{z} * g.ny + y) * g.nx);
            for (int x = x0; x < x1; ++x) sum += input.counts[row + static_cast<size_t>(x)];
          }
        }
        if (sum > kMaxValue) {
          return absl::InvalidArgumentError(absl::StrCat("grid.counts: coded cell (", i, ", ", j,
                                                         ", ", k, ") holds ", sum,
                                                         " particles, more than 2^32 - 1"));
        }
        (*values)[idx] = static_cast<uint32_t>(sum);
        const double cells = static_cast<double>((x1 - x0) * (y1 - y0) * (z1 - z0));
        *max_density = std::max(*max_density, static_cast<double>(sum) / cells);
      }
    }
  }
  return absl::OkStatus();
}

// How a brick is quantised for the error bound e: a tolerance of `tol` half particles per coded
// value, intra bins of tol + 1 counts and residual bins of 2 tol + 1 half particles, both
// decoding to their centre; `error` is the bound that achieves, in particles per grid cell.
struct BrickTolerance {
  int64_t tol;
  uint64_t intra_step;
  int64_t residual_step;
  double error;
};

BrickTolerance ToleranceOf(const GridGeometry& g, const BrickBox& box, double e) {
  const int min_cells = g.CellsCovered(box.hi[0] - 1, box.hi[1] - 1, box.hi[2] - 1);
  const double tol_halves = std::floor(2.0 * e * static_cast<double>(min_cells));
  const int64_t tol =
      static_cast<int64_t>(std::min(tol_halves, static_cast<double>(kMaxValue - 1)));
  return {tol, static_cast<uint64_t>(tol) + 1, 2 * tol + 1,
          0.5 * static_cast<double>(tol) / min_cells};
}

// How one coded brick is written (its header) and how wide its codes are.
struct BrickCode {
  uint8_t mode;
  uint8_t width;
  uint64_t step;
  uint64_t lo;
};

uint32_t BrickMinimum(const GridGeometry& g, const BrickBox& box, const uint32_t* values,
                      uint32_t* vmax) {
  uint32_t vmin = std::numeric_limits<uint32_t>::max();
  *vmax = 0;
  ForEachCell(g, box, [&](size_t idx) {
    vmin = std::min(vmin, values[idx]);
    *vmax = std::max(*vmax, values[idx]);
  });
  return vmin;
}

// Quantisation of a keyframe brick: nullopt when it is skipped (every value within the
// tolerance of zero), else intra codes into q[0, cells) and the decoder's reconstruction into
// recon (region order, half particles).
std::optional<BrickCode> QuantiseKeyBrick(const GridGeometry& g, const BrickBox& box,
                                          const BrickTolerance& t, const uint32_t* values,
                                          uint64_t* q, uint64_t* recon) {
  uint32_t vmax = 0;
  const uint64_t lo = BrickMinimum(g, box, values, &vmax);
  if (2 * uint64_t{vmax} <= static_cast<uint64_t>(t.tol)) return std::nullopt;
  const uint64_t step = t.intra_step;
  uint64_t qmax = 0;
  size_t at = 0;
  ForEachCell(g, box, [&](size_t idx) {
    const uint64_t code = (values[idx] - lo) / step;
    q[at++] = code;
    qmax = std::max(qmax, code);
    recon[idx] = IntraHalves(code, step, lo);
  });
  return BrickCode{kModeIntra, static_cast<uint8_t>(ByteWidth(qmax)), step, lo};
}

// Keyframe match of a delta brick: nullopt when it is skipped (every value within the tolerance
// of the keyframe's), else the cheaper of residual codes against the keyframe (`key`, half
// particles) and intra codes (noisy bricks), into q[0, cells).
std::optional<BrickCode> QuantiseDeltaBrick(const GridGeometry& g, const BrickBox& box,
                                            const BrickTolerance& t, const uint32_t* values,
                                            const uint64_t* key, uint64_t* q) {
  uint32_t vmax = 0;
  const uint64_t lo = BrickMinimum(g, box, values, &vmax);
  const uint64_t step = t.intra_step;
  // When the keyframe is whole here and tol even, the (even) differences allow a step of
  // 2 tol + 2 half particles: the odd value each bin leaves out never occurs.
  int64_t residual_step = t.residual_step;
  if (t.tol % 2 == 0) {
    bool whole = true;
    ForEachCell(g, box, [&](size_t idx) { whole = whole && key[idx] % 2 == 0; });
    if (whole) residual_step = t.residual_step + 1;
  }
  bool all_zero = true;
  uint64_t residual_bits = 0;
  uint64_t intra_bits = 0;
  uint64_t rmax = 0;
  uint64_t imax = 0;
  size_t at = 0;
  ForEachCell(g, box, [&](size_t idx) {
    const int64_t d = 2 * int64_t{values[idx]} - static_cast<int64_t>(key[idx]);
    const int64_t rq = FloorDiv(d + t.tol, residual_step);
    const uint64_t zq = ZigZagEncode(rq);
    const uint64_t iq = (values[idx] - lo) / step;
    all_zero = all_zero && rq == 0;
    residual_bits += static_cast<uint64_t>(BitLength(zq));
    intra_bits += static_cast<uint64_t>(BitLength(iq));
    rmax = std::max(rmax, zq);
    imax = std::max(imax, iq);
    q[at++] = zq;
  });
  if (all_zero) return std::nullopt;
  if (intra_bits < residual_bits) {
    at = 0;
    ForEachCell(g, box, [&](size_t idx) { q[at++] = (values[idx] - lo) / step; });
    return BrickCode{kModeIntra, static_cast<uint8_t>(ByteWidth(imax)), step, lo};
  }
  return BrickCode{kModeResidual, static_cast<uint8_t>(ByteWidth(rmax)),
                   static_cast<uint64_t>(residual_step), lo};
}

// Header stage: the message's fields (everything but the payload).
void WriteGridFields(const GridGeometry& g, double stated_error, bool keyframe,
                     uint64_t keyframe_tick, size_t coded_bricks, smoke::v1::EncodedGrid* out) {
  out->Clear();
  out->set_format_version(kGridFormatVersion);
  out->set_nx(static_cast<uint32_t>(g.nx));
  out->set_ny(static_cast<uint32_t>(g.ny));
  out->set_nz(static_cast<uint32_t>(g.nz));
  out->set_cell_size_m(g.cell_size_m);
  out->set_lod(static_cast<uint32_t>(g.lod));
  smoke::v1::CellBox* roi = out->mutable_roi();
  roi->set_origin_x(static_cast<uint32_t>(g.origin[0]));
  roi->set_origin_y(static_cast<uint32_t>(g.origin[1]));
  roi->set_origin_z(static_cast<uint32_t>(g.origin[2]));
  roi->set_size_x(static_cast<uint32_t>(g.size[0]));
  roi->set_size_y(static_cast<uint32_t>(g.size[1]));
  roi->set_size_z(static_cast<uint32_t>(g.size[2]));
  out->set_brick_size(kBrickSize);
  out->set_max_abs_error(stated_error);
  out->set_keyframe(keyframe);
  out->set_keyframe_tick(keyframe_tick);
  out->set_coded_bricks(static_cast<uint32_t>(coded_bricks));
}

}  // namespace

absl::Status GridEncoder::Encode(const GridInput& input, uint64_t tick, bool keyframe,
                                 smoke::v1::EncodedGrid* out) {
  absl::StatusOr<GridGeometry> geometry_or = GeometryOf(input);
  if (!geometry_or.ok()) return geometry_or.status();
  const GridGeometry& g = *geometry_or;
  keyframe = keyframe || !has_keyframe_ || !(g == keyframe_geometry_);
  double max_density = 0.0;
  absl::Status s = SumCodedCells(input, g, &values_, &max_density);
  if (!s.ok()) return s;
  const double e = std::max(options_.max_abs_error, options_.max_error_fraction * max_density);
  const double stated_error = QuantiseBricks(g, e, keyframe);
  WritePayload();
  WriteGridFields(g, stated_error, keyframe, keyframe ? tick : keyframe_tick_, coded_bricks_.size(),
                  out);
  s = compressor_.Compress(raw_, out->mutable_payload(), ends_);
  if (!s.ok()) return s;
  if (keyframe) {
    has_keyframe_ = true;
    keyframe_tick_ = tick;
    keyframe_geometry_ = g;
    keyframe_values_.swap(recon_);
  }
  return absl::OkStatus();
}

double GridEncoder::QuantiseBricks(const GridGeometry& g, double e, bool keyframe) {
  const BrickGrid bg = BricksOf(g);
  const int64_t bricks = bg.count();
  const size_t coded = static_cast<size_t>(g.coded_cells());
  if (keyframe) recon_.assign(coded, 0);
  q_.resize(coded);  // quantised values of the coded bricks, brick after brick
  coded_bricks_.clear();
  mask_.assign(static_cast<size_t>((bricks + 7) / 8), 0);
  size_t q_used = 0;
  double stated_error = 0.0;
  for (int64_t b = 0; b < bricks; ++b) {
    const BrickBox box = BoxOf(g, bg, b);
    const BrickTolerance t = ToleranceOf(g, box, e);
    stated_error = std::max(stated_error, t.error);
    uint64_t* q = q_.data() + q_used;
    const std::optional<BrickCode> code =
        keyframe ? QuantiseKeyBrick(g, box, t, values_.data(), q, recon_.data())
                 : QuantiseDeltaBrick(g, box, t, values_.data(), keyframe_values_.data(), q);
    if (!code.has_value()) continue;
    mask_[static_cast<size_t>(b / 8)] |= static_cast<uint8_t>(1u << (b % 8));
    coded_bricks_.push_back(
        {b, q_used, box.cells(), code->mode, code->width, code->step, code->lo});
    q_used += static_cast<size_t>(box.cells());
  }
  return stated_error;
}

void GridEncoder::WritePayload() {
  ByteWriter w(&raw_);
  ends_.clear();
  w.PutBytes(mask_);
  ends_.push_back(w.size());
  for (const CodedBrick& cb : coded_bricks_) {
    w.PutU8(static_cast<uint8_t>(cb.mode << 4 | cb.width));
    w.PutVarint(cb.step);
    if (cb.mode == kModeIntra) w.PutVarint(cb.lo);
  }
  ends_.push_back(w.size());
  // The values of the one-byte bricks as pair bytes (most are small: pairs of cells share a
  // byte), then the planes of the wider bricks.
  pair_codes_.clear();
  for (const CodedBrick& cb : coded_bricks_) {
    if (cb.width != 1) continue;
    const uint64_t* src = q_.data() + cb.q_offset;
    for (int c = 0; c < cb.cells; ++c) pair_codes_.push_back(static_cast<uint8_t>(src[c]));
  }
  WritePairs(pair_codes_.data(), pair_codes_.size(), &w, &ends_);
  for (int p = 0; p < kMaxValueWidth; ++p) {
    for (const CodedBrick& cb : coded_bricks_) {
      if (cb.width <= p || cb.width == 1) continue;
      uint8_t* dst = w.Extend(static_cast<size_t>(cb.cells));
      const uint64_t* src = q_.data() + cb.q_offset;
      for (int c = 0; c < cb.cells; ++c) dst[c] = static_cast<uint8_t>(src[c] >> (8 * p));
    }
    ends_.push_back(w.size());
  }
}

// ---------------------------------------------------------------------------------------------
// Decoder: the one reader of format kGridFormatVersion, a pipeline of stages.
//   1. fields        ReadGridGeometry, CheckAgainstKeyframe: the message's fields
//   2. entropy       zstd, within the bound the fields allow (PayloadBound)
//   3. bricks        ReadBrickMask, ReadBrickHeaders: which bricks are coded and how
//   4. values        the pair bytes and the value planes, then ReconstructBricks from zeros
//                    or the keyframe, in half particles
//   5. output        ToFloats, and a keyframe becomes the decoder's keyframe

namespace {

absl::Status CheckGridFields(const smoke::v1::EncodedGrid& msg, const GridDecoderLimits& limits) {
  const std::array<uint32_t, 3> n = {msg.nx(), msg.ny(), msg.nz()};
  static constexpr const char* kNames[3] = {"nx", "ny", "nz"};
  for (size_t a = 0; a < 3; ++a) {
    if (n[a] < 1 || n[a] > static_cast<uint32_t>(kMaxGridDim)) {
      return absl::DataLossError(
          absl::StrCat("grid.", kNames[a], ": ", n[a], " is not in [1, ", kMaxGridDim, "]"));
    }
  }
  const int64_t cells = int64_t{n[0]} * n[1] * n[2];
  if (cells > limits.max_grid_cells) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "grid: ", cells, " cells exceed this decoder's limit of ", limits.max_grid_cells));
  }
  if (!std::isfinite(msg.cell_size_m()) || !(msg.cell_size_m() > 0.0)) {
    return absl::DataLossError(
        absl::StrCat("grid.cell_size_m: ", msg.cell_size_m(), " is not finite and > 0"));
  }
  if (msg.lod() > static_cast<uint32_t>(kMaxLod)) {
    return absl::DataLossError(
        absl::StrCat("grid.lod: ", msg.lod(), " is not in [0, ", kMaxLod, "]"));
  }
  if (msg.brick_size() != static_cast<uint32_t>(kBrickSize)) {
    return absl::DataLossError(
        absl::StrCat("grid.brick_size: ", msg.brick_size(), " is not ", kBrickSize));
  }
  if (!std::isfinite(msg.max_abs_error()) || msg.max_abs_error() < 0.0) {
    return absl::DataLossError(
        absl::StrCat("grid.max_abs_error: ", msg.max_abs_error(), " is not finite and >= 0"));
  }
  return absl::OkStatus();
}

// The geometry the fields state, checked: dimensions, limits, lod, region and brick count.
absl::StatusOr<GridGeometry> ReadGridGeometry(const smoke::v1::EncodedGrid& msg,
                                              const GridDecoderLimits& limits) {
  absl::Status s = CheckGridFields(msg, limits);
  if (!s.ok()) return s;
  GridGeometry g;
  g.nx = static_cast<int>(msg.nx());
  g.ny = static_cast<int>(msg.ny());
  g.nz = static_cast<int>(msg.nz());
  g.cell_size_m = msg.cell_size_m();
  g.lod = static_cast<int>(msg.lod());
  const smoke::v1::CellBox& roi = msg.roi();
  const std::array<int, 3> n = {g.nx, g.ny, g.nz};
  const std::array<uint32_t, 3> origin = {roi.origin_x(), roi.origin_y(), roi.origin_z()};
  const std::array<uint32_t, 3> size = {roi.size_x(), roi.size_y(), roi.size_z()};
  for (size_t a = 0; a < 3; ++a) {
    const uint64_t coded = static_cast<uint64_t>(CeilDiv(n[a], g.factor()));
    if (size[a] < 1 || uint64_t{origin[a]} + size[a] > coded) {
      return absl::DataLossError(absl::StrCat("grid.roi: axis ", a, ": [", origin[a], ", ",
                                              uint64_t{origin[a]} + size[a],
                                              ") is empty or outside the ", coded, " coded cells"));
    }
    g.origin[a] = static_cast<int>(origin[a]);
    g.size[a] = static_cast<int>(size[a]);
  }
  const int64_t bricks = BricksOf(g).count();
  if (msg.coded_bricks() > bricks) {
    return absl::DataLossError(absl::StrCat("grid.coded_bricks: ", msg.coded_bricks(),
                                            " exceeds the ", bricks, " bricks of the grid"));
  }
  return g;
}

// The most raw payload bytes `coded_bricks` bricks of `g` can hold, before decompressing.
size_t PayloadBound(const GridGeometry& g, size_t coded_bricks) {
  const size_t mask_bytes = static_cast<size_t>((BricksOf(g).count() + 7) / 8);
  const size_t max_cells = std::min(static_cast<size_t>(g.coded_cells()),
                                    coded_bricks * size_t{kBrickSize * kBrickSize * kBrickSize});
  return mask_bytes + coded_bricks * kMaxBrickHeaderBytes + max_cells * kMaxValueWidth;
}

absl::Status ReadBrickMask(ByteReader* r, int64_t bricks, size_t coded_bricks,
                           absl::Span<const uint8_t>* mask) {
  const size_t mask_bytes = static_cast<size_t>((bricks + 7) / 8);
  if (!r->ReadSpan(mask_bytes, mask)) return GridDataLoss("truncated in the brick mask");
  size_t set = 0;
  for (uint8_t byte : *mask) set += static_cast<size_t>(std::popcount(byte));
  if (bricks % 8 != 0 && ((*mask)[mask_bytes - 1] >> (bricks % 8)) != 0) {
    return GridDataLoss("brick mask has bits set beyond the last brick");
  }
  if (set != coded_bricks) {
    return GridDataLoss(
        absl::StrCat("brick mask marks ", set, " bricks, grid.coded_bricks says ", coded_bricks));
  }
  return absl::OkStatus();
}

// One brick header: u8 mode << 4 | width, varint step, varint lo (intra only), checked.
absl::Status ReadBrickHeader(ByteReader* r, int64_t b, bool keyframe, uint8_t* mode, uint8_t* width,
                             uint64_t* step, uint64_t* lo) {
  uint8_t mode_width = 0;
  if (!r->ReadU8(&mode_width) || !r->ReadVarint(step)) {
    return GridDataLoss(absl::StrCat("brick ", b, ": truncated header"));
  }
  *mode = static_cast<uint8_t>(mode_width >> 4);
  *width = static_cast<uint8_t>(mode_width & 0x0f);
  if (*mode > kModeResidual) {
    return GridDataLoss(absl::StrCat("brick ", b, ": mode ", int{*mode}, " is unknown"));
  }
  if (*mode == kModeResidual && keyframe) {
    return GridDataLoss(absl::StrCat("brick ", b, ": mode 1 (residual) in a keyframe"));
  }
  if (*width > kMaxValueWidth) {
    return GridDataLoss(
        absl::StrCat("brick ", b, ": value width ", int{*width}, " exceeds ", kMaxValueWidth));
  }
  const bool halves = *mode == kModeResidual;  // a residual step is in half particles
  if (*step < 1 || *step > (halves ? kMaxResidualStep : kMaxValue)) {
    return GridDataLoss(
        absl::StrCat("brick ", b, ": step ", *step, " is not in [1, 2^", halves ? 33 : 32, ")"));
  }
  *lo = 0;
  if (*mode == kModeIntra) {
    if (!r->ReadVarint(lo)) return GridDataLoss(absl::StrCat("brick ", b, ": truncated header"));
    if (*lo > kMaxValue) {
      return GridDataLoss(absl::StrCat("brick ", b, ": offset ", *lo, " exceeds 2^32 - 1"));
    }
  }
  return absl::OkStatus();
}

// Output stage: half particles to particles (values <= 2^33: a signed conversion is one
// instruction where uint64 -> float branches).
void ToFloats(const std::vector<uint64_t>& halves, std::vector<float>* out) {
  out->resize(halves.size());
  float* dst = out->data();
  const uint64_t* src = halves.data();
  for (size_t i = 0; i < halves.size(); ++i) {
    dst[i] = 0.5f * static_cast<float>(static_cast<int64_t>(src[i]));
  }
}

}  // namespace

absl::Status GridDecoder::Decode(const smoke::v1::EncodedGrid& msg, DecodedGrid* out) {
  if (msg.format_version() != static_cast<uint32_t>(kGridFormatVersion)) {
    return absl::UnimplementedError(absl::StrCat("grid.format_version: ", msg.format_version(),
                                                 " is not supported (this decoder reads ",
                                                 kGridFormatVersion, ")"));
  }
  absl::StatusOr<GridGeometry> geometry_or = ReadGridGeometry(msg, limits_);
  if (!geometry_or.ok()) return geometry_or.status();
  const GridGeometry& g = *geometry_or;
  absl::Status s = CheckAgainstKeyframe(msg, g);
  if (!s.ok()) return s;
  s = decompressor_.Decompress(msg.payload(), PayloadBound(g, msg.coded_bricks()), &raw_);
  if (!s.ok()) return absl::Status(s.code(), absl::StrCat("grid payload: ", s.message()));
  ByteReader r(raw_);
  absl::Span<const uint8_t> mask;
  s = ReadBrickMask(&r, BricksOf(g).count(), msg.coded_bricks(), &mask);
  if (!s.ok()) return s;
  size_t paired_cells = 0;
  size_t plane_bytes = 0;
  s = ReadBrickHeaders(&r, g, msg.keyframe(), mask, &paired_cells, &plane_bytes);
  if (!s.ok()) return s;
  pairs_.resize(paired_cells);
  if (!ReadPairs(&r, paired_cells, pairs_.data())) {
    return GridDataLoss(
        absl::StrCat("truncated or bad in the pair bytes of ", paired_cells, " values"));
  }
  if (r.remaining() != plane_bytes) {
    return GridDataLoss(absl::StrCat(
        r.remaining() < plane_bytes ? "truncated: " : "trailing bytes: ", r.remaining(),
        " value bytes for ", plane_bytes, " expected"));
  }
  ReconstructBricks(g, msg.keyframe(),
                    reinterpret_cast<const uint8_t*>(raw_.data()) + r.position());
  ToFloats(halves_, &out->values);
  out->geometry = g;
  out->keyframe = msg.keyframe();
  out->keyframe_tick = msg.keyframe_tick();
  out->max_abs_error = msg.max_abs_error();
  if (msg.keyframe()) {
    has_keyframe_ = true;
    keyframe_tick_ = msg.keyframe_tick();
    keyframe_geometry_ = g;
    keyframe_values_.swap(halves_);
  }
  return absl::OkStatus();
}

absl::Status GridDecoder::CheckAgainstKeyframe(const smoke::v1::EncodedGrid& msg,
                                               const GridGeometry& g) const {
  if (msg.keyframe()) return absl::OkStatus();
  if (!has_keyframe_ || keyframe_tick_ != msg.keyframe_tick()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "grid: the delta needs the keyframe of tick ", msg.keyframe_tick(), "; this decoder ",
        has_keyframe_ ? absl::StrCat("holds the keyframe of tick ", keyframe_tick_)
                      : std::string("holds no keyframe")));
  }
  if (!(g == keyframe_geometry_)) {
    return absl::DataLossError(absl::StrCat(
        "grid: the delta's geometry (dimensions, lod, roi) differs from its keyframe (tick ",
        keyframe_tick_, ")"));
  }
  return absl::OkStatus();
}

absl::Status GridDecoder::ReadBrickHeaders(ByteReader* r, const GridGeometry& g, bool keyframe,
                                           absl::Span<const uint8_t> mask, size_t* paired_cells,
                                           size_t* plane_bytes) {
  const BrickGrid bg = BricksOf(g);
  const int64_t bricks = bg.count();
  bricks_.clear();
  *paired_cells = 0;
  *plane_bytes = 0;
  for (int64_t b = 0; b < bricks; ++b) {
    if ((mask[static_cast<size_t>(b / 8)] >> (b % 8) & 1) == 0) continue;
    Brick brick{static_cast<int>(b), 0, 0, 0, 0, BoxOf(g, bg, b).cells()};
    absl::Status s =
        ReadBrickHeader(r, b, keyframe, &brick.mode, &brick.width, &brick.step, &brick.lo);
    if (!s.ok()) return s;
    // One-byte bricks are in the pair bytes, the wider ones in the planes.
    if (brick.width == 1) {
      *paired_cells += static_cast<size_t>(brick.cells);
    } else {
      *plane_bytes += static_cast<size_t>(brick.cells) * brick.width;
    }
    bricks_.push_back(brick);
  }
  return absl::OkStatus();
}

void GridDecoder::ReconstructBricks(const GridGeometry& g, bool keyframe, const uint8_t* planes) {
  // Plane p holds, brick after brick, byte p of the bricks whose width exceeds p (and 1).
  std::array<size_t, kMaxValueWidth> cursor{};
  size_t at = 0;
  for (int p = 0; p < kMaxValueWidth; ++p) {
    cursor[static_cast<size_t>(p)] = at;
    for (const Brick& brick : bricks_) {
      if (brick.width > p && brick.width != 1) at += static_cast<size_t>(brick.cells);
    }
  }
  if (keyframe) {
    halves_.assign(static_cast<size_t>(g.coded_cells()), 0);
  } else {
    halves_.assign(keyframe_values_.begin(), keyframe_values_.end());
  }
  const BrickGrid bg = BricksOf(g);
  uint64_t* values = halves_.data();
  size_t pair_at = 0;
  for (const Brick& brick : bricks_) {
    const bool paired = brick.width == 1;
    const int width = paired ? 0 : brick.width;  // bytes in the planes
    // Locals, not loads through `brick` and `cursor`, which the stores to `values` may alias.
    const uint64_t step = brick.step;
    const uint64_t lo = brick.lo;
    const uint8_t* pairs = pairs_.data() + pair_at;
    std::array<const uint8_t*, kMaxValueWidth> plane{};
    for (int p = 0; p < width; ++p)
      plane[static_cast<size_t>(p)] = planes + cursor[static_cast<size_t>(p)];
    auto code = [&](size_t c) {
      if (paired) return uint64_t{pairs[c]};
      uint64_t q = 0;
      for (int p = 0; p < width; ++p) q |= uint64_t{plane[static_cast<size_t>(p)][c]} << (8 * p);
      return q;
    };
    size_t c = 0;
    const BrickBox box = BoxOf(g, bg, brick.index);
    if (brick.mode == kModeIntra) {
      ForEachCell(g, box, [&](size_t idx) { values[idx] = IntraHalves(code(c++), step, lo); });
    } else {
      ForEachCell(g, box, [&](size_t idx) {
        values[idx] = ResidualHalves(values[idx], ZigZagDecode(code(c++)), step);
      });
    }
    for (int p = 0; p < width; ++p) cursor[static_cast<size_t>(p)] += c;
    if (paired) pair_at += c;
  }
}

}  // namespace smoke::codec
