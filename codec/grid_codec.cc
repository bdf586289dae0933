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
//   pairs    format 2: the values of the width-1 bricks, in brick order, as pair bytes (byte_io.h)
//   planes   for p in [0, 5): for each coded brick with width > p (format 2: and > 1): byte p of
//            each cell's value
constexpr uint8_t kModeIntra = 0;
constexpr uint8_t kModeResidual = 1;
constexpr int kMaxValueWidth = 5;  // residual codes of 34-bit differences
constexpr uint64_t kMaxValue = std::numeric_limits<uint32_t>::max();
// Reconstructions are kept in half particles (format 2 centres even steps on half-integers).
constexpr uint64_t kMaxHalves = 2 * kMaxValue;
constexpr uint64_t kMaxResidualStep = (uint64_t{1} << 33) - 1;  // format 2, in half particles
constexpr size_t kMaxBrickHeaderBytes = 1 + 5 + 5;

int CeilDiv(int a, int b) { return (a + b - 1) / b; }

int64_t FloorDiv(int64_t a, int64_t b) {  // b > 0
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

int BitLength(uint64_t v) { return 64 - std::countl_zero(v); }

// Intra: lo + q step particles, plus `offset` half particles (format 2: step - 1, the centre of
// the step's bin; format 1: 0), saturating. step, lo <= 2^32 - 1. In half particles.
uint64_t IntraHalves(uint64_t q, uint64_t step, uint64_t lo, uint64_t offset) {
  if (q > kMaxValue) return kMaxHalves;
  const uint64_t v = std::min(lo + q * step, kMaxValue);
  return std::min(2 * v + offset, kMaxHalves);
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
        (*out)[idx] = geometry.lod == 0 ? v : v / static_cast<float>(geometry.CellsCovered(i, j, k));
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Encoder

absl::StatusOr<GridEncoder> GridEncoder::Create(const GridEncoderOptions& options) {
  if (options.lod < 0 || options.lod > kMaxLod) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid options.lod: ", options.lod, " is not in [0, ", kMaxLod, "]"));
  }
  if (!std::isfinite(options.max_error_fraction) || options.max_error_fraction < 0.0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "grid options.max_error_fraction: ", options.max_error_fraction, " is not finite and >= 0"));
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
      return absl::InvalidArgumentError(absl::StrCat("grid.", kNames[a], ": ", n[static_cast<size_t>(a)],
                                                     " is not in [1, ", kMaxGridDim, "]"));
    }
  }
  const int64_t cells = int64_t{input.nx} * input.ny * input.nz;
  if (cells > kMaxGridCells) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid: ", cells, " cells exceed the limit of ", kMaxGridCells));
  }
  if (static_cast<int64_t>(input.counts.size()) != cells) {
    return absl::InvalidArgumentError(absl::StrCat("grid.counts: ", input.counts.size(),
                                                   " values for ", cells, " cells"));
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

absl::Status GridEncoder::Encode(const GridInput& input, uint64_t tick, bool keyframe,
                                 smoke::v1::EncodedGrid* out) {
  absl::StatusOr<GridGeometry> geometry_or = GeometryOf(input);
  if (!geometry_or.ok()) return geometry_or.status();
  const GridGeometry& g = *geometry_or;
  keyframe = keyframe || !has_keyframe_ || !(g == keyframe_geometry_);

  // Coded values: sums over the f^3 blocks of the region.
  const int f = g.factor();
  const size_t coded = static_cast<size_t>(g.coded_cells());
  values_.resize(coded);
  double max_density = 0.0;
  {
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
            return absl::InvalidArgumentError(absl::StrCat(
                "grid.counts: coded cell (", i, ", ", j, ", ", k, ") holds ", sum,
                " particles, more than 2^32 - 1"));
          }
          values_[idx] = static_cast<uint32_t>(sum);
          const double cells = static_cast<double>((x1 - x0) * (y1 - y0) * (z1 - z0));
          max_density = std::max(max_density, static_cast<double>(sum) / cells);
        }
      }
    }
  }
  const double e = std::max(options_.max_abs_error, options_.max_error_fraction * max_density);

  const BrickGrid bg = BricksOf(g);
  const int64_t bricks = bg.count();
  if (keyframe) recon_.assign(coded, 0);
  q_.resize(coded);  // quantised values of the coded bricks, brick after brick

  coded_bricks_.clear();
  mask_.assign(static_cast<size_t>((bricks + 7) / 8), 0);
  size_t q_used = 0;
  double stated_error = 0.0;

  for (int64_t b = 0; b < bricks; ++b) {
    const BrickBox box = BoxOf(g, bg, b);
    // Tolerance in half particles of a coded value: intra bins of `step` counts decode to their
    // centre (a half-integer for even steps), residual bins of 2 tol + 1 half particles too.
    const int min_cells = g.CellsCovered(box.hi[0] - 1, box.hi[1] - 1, box.hi[2] - 1);
    const double tol_halves = std::floor(2.0 * e * static_cast<double>(min_cells));
    const int64_t tol = static_cast<int64_t>(std::min(tol_halves, static_cast<double>(kMaxValue - 1)));
    const uint64_t step = static_cast<uint64_t>(tol) + 1;
    const int64_t residual_step = 2 * tol + 1;
    stated_error = std::max(stated_error, 0.5 * static_cast<double>(tol) / min_cells);

    uint32_t vmin = std::numeric_limits<uint32_t>::max();
    uint32_t vmax = 0;
    ForEachCell(g, box, [&](size_t idx) {
      vmin = std::min(vmin, values_[idx]);
      vmax = std::max(vmax, values_[idx]);
    });
    const uint64_t lo = vmin;
    CodedBrick cb{b, q_used, box.cells(), kModeIntra, 0, step, lo};

    if (keyframe) {
      if (2 * uint64_t{vmax} <= static_cast<uint64_t>(tol)) continue;  // skipped: decodes as zeros
      uint64_t qmax = 0;
      size_t at = q_used;
      ForEachCell(g, box, [&](size_t idx) {
        const uint64_t q = (values_[idx] - lo) / step;
        q_[at++] = q;
        qmax = std::max(qmax, q);
        recon_[idx] = IntraHalves(q, step, lo, step - 1);
      });
      cb.width = static_cast<uint8_t>(ByteWidth(qmax));
    } else {
      // Residual against the keyframe, or intra when that is cheaper (noisy bricks).
      bool all_zero = true;
      uint64_t residual_bits = 0;
      uint64_t intra_bits = 0;
      uint64_t rmax = 0;
      uint64_t imax = 0;
      // When the keyframe is whole here and tol even, the (even) differences allow a step of
      // 2 tol + 2 half particles: the odd value each bin leaves out never occurs.
      int64_t brick_residual_step = residual_step;
      if (tol % 2 == 0) {
        bool whole = true;
        ForEachCell(g, box, [&](size_t idx) { whole = whole && keyframe_values_[idx] % 2 == 0; });
        if (whole) brick_residual_step = residual_step + 1;
      }
      size_t at = q_used;
      ForEachCell(g, box, [&](size_t idx) {
        const int64_t d = 2 * int64_t{values_[idx]} - static_cast<int64_t>(keyframe_values_[idx]);
        const int64_t rq = FloorDiv(d + tol, brick_residual_step);
        const uint64_t zq = ZigZagEncode(rq);
        const uint64_t iq = (values_[idx] - lo) / step;
        all_zero = all_zero && rq == 0;
        residual_bits += static_cast<uint64_t>(BitLength(zq));
        intra_bits += static_cast<uint64_t>(BitLength(iq));
        rmax = std::max(rmax, zq);
        imax = std::max(imax, iq);
        q_[at++] = zq;
      });
      if (all_zero) continue;  // skipped: decodes as the keyframe
      if (intra_bits < residual_bits) {
        at = q_used;
        ForEachCell(g, box, [&](size_t idx) { q_[at++] = (values_[idx] - lo) / step; });
        cb.width = static_cast<uint8_t>(ByteWidth(imax));
      } else {
        cb.mode = kModeResidual;
        cb.step = static_cast<uint64_t>(brick_residual_step);
        cb.width = static_cast<uint8_t>(ByteWidth(rmax));
      }
    }
    mask_[static_cast<size_t>(b / 8)] |= static_cast<uint8_t>(1u << (b % 8));
    q_used += static_cast<size_t>(cb.cells);
    coded_bricks_.push_back(cb);
  }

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
  out->set_keyframe_tick(keyframe ? tick : keyframe_tick_);
  out->set_coded_bricks(static_cast<uint32_t>(coded_bricks_.size()));
  absl::Status s = compressor_.Compress(raw_, out->mutable_payload(), ends_);
  if (!s.ok()) return s;

  if (keyframe) {
    has_keyframe_ = true;
    keyframe_tick_ = tick;
    keyframe_geometry_ = g;
    keyframe_values_.swap(recon_);
  }
  return absl::OkStatus();
}

// ---------------------------------------------------------------------------------------------
// Decoder

absl::Status GridDecoder::Decode(const smoke::v1::EncodedGrid& msg, DecodedGrid* out) {
  if (msg.format_version() < 1 || msg.format_version() > kGridFormatVersion) {
    return absl::UnimplementedError(absl::StrCat("grid.format_version: ", msg.format_version(),
                                                 " is not supported (this decoder reads 1 to ",
                                                 kGridFormatVersion, ")"));
  }
  const bool format2 = msg.format_version() >= 2;
  const std::array<uint32_t, 3> n = {msg.nx(), msg.ny(), msg.nz()};
  static constexpr const char* kNames[3] = {"nx", "ny", "nz"};
  for (size_t a = 0; a < 3; ++a) {
    if (n[a] < 1 || n[a] > static_cast<uint32_t>(kMaxGridDim)) {
      return absl::DataLossError(
          absl::StrCat("grid.", kNames[a], ": ", n[a], " is not in [1, ", kMaxGridDim, "]"));
    }
  }
  const int64_t cells = int64_t{n[0]} * n[1] * n[2];
  if (cells > limits_.max_grid_cells) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "grid: ", cells, " cells exceed this decoder's limit of ", limits_.max_grid_cells));
  }
  if (!std::isfinite(msg.cell_size_m()) || !(msg.cell_size_m() > 0.0)) {
    return absl::DataLossError(
        absl::StrCat("grid.cell_size_m: ", msg.cell_size_m(), " is not finite and > 0"));
  }
  if (msg.lod() > static_cast<uint32_t>(kMaxLod)) {
    return absl::DataLossError(absl::StrCat("grid.lod: ", msg.lod(), " is not in [0, ", kMaxLod, "]"));
  }
  if (msg.brick_size() != static_cast<uint32_t>(kBrickSize)) {
    return absl::DataLossError(
        absl::StrCat("grid.brick_size: ", msg.brick_size(), " is not ", kBrickSize));
  }
  if (!std::isfinite(msg.max_abs_error()) || msg.max_abs_error() < 0.0) {
    return absl::DataLossError(
        absl::StrCat("grid.max_abs_error: ", msg.max_abs_error(), " is not finite and >= 0"));
  }
  GridGeometry g;
  g.nx = static_cast<int>(n[0]);
  g.ny = static_cast<int>(n[1]);
  g.nz = static_cast<int>(n[2]);
  g.cell_size_m = msg.cell_size_m();
  g.lod = static_cast<int>(msg.lod());
  {
    const smoke::v1::CellBox& roi = msg.roi();
    const std::array<uint32_t, 3> origin = {roi.origin_x(), roi.origin_y(), roi.origin_z()};
    const std::array<uint32_t, 3> size = {roi.size_x(), roi.size_y(), roi.size_z()};
    for (size_t a = 0; a < 3; ++a) {
      const uint64_t coded = static_cast<uint64_t>(CeilDiv(static_cast<int>(n[a]), g.factor()));
      if (size[a] < 1 || uint64_t{origin[a]} + size[a] > coded) {
        return absl::DataLossError(absl::StrCat("grid.roi: axis ", a, ": [", origin[a], ", ",
                                                uint64_t{origin[a]} + size[a],
                                                ") is empty or outside the ", coded,
                                                " coded cells"));
      }
      g.origin[a] = static_cast<int>(origin[a]);
      g.size[a] = static_cast<int>(size[a]);
    }
  }
  const BrickGrid bg = BricksOf(g);
  const int64_t bricks = bg.count();
  if (msg.coded_bricks() > bricks) {
    return absl::DataLossError(absl::StrCat("grid.coded_bricks: ", msg.coded_bricks(),
                                            " exceeds the ", bricks, " bricks of the grid"));
  }
  if (!msg.keyframe()) {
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
  }

  // Everything the payload can hold for this geometry, before decompressing into memory.
  const size_t mask_bytes = static_cast<size_t>((bricks + 7) / 8);
  const size_t coded_bricks = msg.coded_bricks();
  const size_t max_cells = std::min(static_cast<size_t>(g.coded_cells()),
                                    coded_bricks * size_t{kBrickSize * kBrickSize * kBrickSize});
  const size_t bound =
      mask_bytes + coded_bricks * kMaxBrickHeaderBytes + max_cells * kMaxValueWidth;
  absl::Status s = decompressor_.Decompress(msg.payload(), bound, &raw_);
  if (!s.ok()) return absl::Status(s.code(), absl::StrCat("grid payload: ", s.message()));

  ByteReader r(raw_);
  absl::Span<const uint8_t> mask;
  if (!r.ReadSpan(mask_bytes, &mask)) return GridDataLoss("truncated in the brick mask");
  size_t set = 0;
  for (uint8_t byte : mask) set += static_cast<size_t>(std::popcount(byte));
  if (bricks % 8 != 0 && (mask[mask_bytes - 1] >> (bricks % 8)) != 0) {
    return GridDataLoss("brick mask has bits set beyond the last brick");
  }
  if (set != coded_bricks) {
    return GridDataLoss(absl::StrCat("brick mask marks ", set, " bricks, grid.coded_bricks says ",
                                     coded_bricks));
  }
  bricks_.clear();
  bricks_.reserve(coded_bricks);
  size_t value_bytes = 0;  // in the planes
  size_t paired_cells = 0;  // format 2: one-byte bricks, in the pair bytes
  for (int64_t b = 0; b < bricks; ++b) {
    if ((mask[static_cast<size_t>(b / 8)] >> (b % 8) & 1) == 0) continue;
    uint8_t mode_width = 0;
    Brick brick{static_cast<int>(b), 0, 0, 0, 0};
    if (!r.ReadU8(&mode_width) || !r.ReadVarint(&brick.step)) {
      return GridDataLoss(absl::StrCat("brick ", b, ": truncated header"));
    }
    brick.mode = static_cast<uint8_t>(mode_width >> 4);
    brick.width = static_cast<uint8_t>(mode_width & 0x0f);
    if (brick.mode > kModeResidual) {
      return GridDataLoss(absl::StrCat("brick ", b, ": mode ", int{brick.mode}, " is unknown"));
    }
    if (brick.mode == kModeResidual && msg.keyframe()) {
      return GridDataLoss(absl::StrCat("brick ", b, ": mode 1 (residual) in a keyframe"));
    }
    if (brick.width > kMaxValueWidth) {
      return GridDataLoss(absl::StrCat("brick ", b, ": value width ", int{brick.width},
                                       " exceeds ", kMaxValueWidth));
    }
    const bool halves = format2 && brick.mode == kModeResidual;  // step in half particles
    if (brick.step < 1 || brick.step > (halves ? kMaxResidualStep : kMaxValue)) {
      return GridDataLoss(absl::StrCat("brick ", b, ": step ", brick.step, " is not in [1, 2^",
                                       halves ? 33 : 32, ")"));
    }
    if (brick.mode == kModeIntra) {
      if (!r.ReadVarint(&brick.lo)) return GridDataLoss(absl::StrCat("brick ", b, ": truncated header"));
      if (brick.lo > kMaxValue) {
        return GridDataLoss(absl::StrCat("brick ", b, ": offset ", brick.lo, " exceeds 2^32 - 1"));
      }
    }
    const size_t cells_b = static_cast<size_t>(BoxOf(g, bg, b).cells());
    if (format2 && brick.width == 1) {
      paired_cells += cells_b;
    } else {
      value_bytes += cells_b * brick.width;
    }
    bricks_.push_back(brick);
  }
  pairs_.resize(paired_cells);
  if (!ReadPairs(&r, paired_cells, pairs_.data())) {
    return GridDataLoss(absl::StrCat("truncated or bad in the pair bytes of ", paired_cells, " values"));
  }
  if (r.remaining() != value_bytes) {
    return GridDataLoss(absl::StrCat(r.remaining() < value_bytes ? "truncated: " : "trailing bytes: ",
                                     r.remaining(), " value bytes for ", value_bytes, " expected"));
  }
  const uint8_t* planes = reinterpret_cast<const uint8_t*>(raw_.data()) + r.position();

  // Plane p holds, brick after brick, byte p of the bricks whose width exceeds p.
  std::array<size_t, kMaxValueWidth> plane_start{};
  {
    size_t at = 0;
    for (int p = 0; p < kMaxValueWidth; ++p) {
      plane_start[static_cast<size_t>(p)] = at;
      for (const Brick& brick : bricks_) {
        if (brick.width > p && !(format2 && brick.width == 1)) {
          at += static_cast<size_t>(BoxOf(g, bg, brick.index).cells());
        }
      }
    }
  }

  // Reconstruct in half particles (halves_), starting from zeros or the keyframe.
  const size_t coded = static_cast<size_t>(g.coded_cells());
  if (msg.keyframe()) {
    halves_.assign(coded, 0);
  } else {
    halves_.assign(keyframe_values_.begin(), keyframe_values_.end());
  }
  std::array<size_t, kMaxValueWidth> cursor = plane_start;
  uint64_t* values = halves_.data();
  size_t pair_at = 0;
  for (const Brick& brick : bricks_) {
    const BrickBox box = BoxOf(g, bg, brick.index);
    const bool paired = format2 && brick.width == 1;
    // One-byte bricks of format 2 read their values from the pair bytes: width 0 in the planes.
    const int width = paired ? 0 : brick.width;
    auto code = [&](size_t c) {
      if (paired) return uint64_t{pairs_[pair_at + c]};
      uint64_t q = 0;
      for (int p = 0; p < width; ++p) q |= uint64_t{planes[cursor[static_cast<size_t>(p)] + c]} << (8 * p);
      return q;
    };
    size_t c = 0;
    if (brick.mode == kModeIntra) {
      const uint64_t offset = format2 ? brick.step - 1 : 0;
      ForEachCell(g, box, [&](size_t idx) {
        values[idx] = IntraHalves(code(c), brick.step, brick.lo, offset);
        ++c;
      });
    } else {
      const uint64_t step = format2 ? brick.step : 2 * brick.step;
      ForEachCell(g, box, [&](size_t idx) {
        values[idx] = ResidualHalves(values[idx], ZigZagDecode(code(c)), step);
        ++c;
      });
    }
    for (int p = 0; p < width; ++p) cursor[static_cast<size_t>(p)] += c;
    if (paired) pair_at += c;
  }
  out->values.resize(coded);
  {
    float* dst = out->values.data();
    const uint64_t* src = halves_.data();
    // Signed conversion (values <= 2^33): one instruction, where uint64 -> float branches.
    for (size_t i = 0; i < coded; ++i) dst[i] = 0.5f * static_cast<float>(static_cast<int64_t>(src[i]));
  }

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

}  // namespace smoke::codec
