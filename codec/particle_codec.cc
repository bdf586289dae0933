#include "codec/particle_codec.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "codec/byte_io.h"
#include "rng/turbulent_kick.h"

namespace smoke::codec {
namespace {

// Raw payload layout (docs/codec.md):
//   keyframe:  absolute section for all `count` particles
//   delta:     kept mask   ceil(keyframe_count / 8) bytes; bit k set: keyframe particle k is sent
//              per axis u8 (mode << 4 | width); then per axis `width` planes of the zigzag
//                residuals: mode 0 r = q - keyframe q, mode 1 r minus the previous kept one's
//              heat change (h - keyframe h) mod 256, one byte per kept particle
//              soot (if present): 4 planes of (float bits XOR keyframe float bits)
//              absolute section for the count - kept new particles
//   absolute:  u8 gap width; planes of the Morton-code gaps (first gap from 0)
//              heat (h - previous h) mod 256, one byte each
//              ids (if present): varint base; u8 width; planes of (id - base)
//              soot (if present): 4 planes of the float bits
constexpr int kMaxResidualWidth = 3;  // zigzag of a difference of two 20-bit residuals
constexpr uint8_t kResidualPlain = 0;  // q - keyframe q
constexpr uint8_t kResidualNeighbour = 1;  // that minus the previous kept particle's
// Format 2 deltas: one byte per kept particle, x + 6 (y + 6 z) of the three zigzag codes when
// each is below 6, else kJointEscape and the codes follow in the escape planes.
constexpr uint32_t kJointBase = 6;
constexpr uint8_t kJointEscape = 255;
constexpr int kMaxGapWidth = 8;
constexpr int kMaxIdWidth = 4;

uint64_t Spread3(uint32_t v) {  // bit i of v -> bit 3i, for 21 bits
  uint64_t x = v & 0x1fffffu;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

uint32_t Compact3(uint64_t x) {  // the inverse of Spread3
  x &= 0x1249249249249249ULL;
  x = (x ^ (x >> 2)) & 0x10c30c30c30c30c3ULL;
  x = (x ^ (x >> 4)) & 0x100f00f00f00f00fULL;
  x = (x ^ (x >> 8)) & 0x1f0000ff0000ffULL;
  x = (x ^ (x >> 16)) & 0x1f00000000ffffULL;
  x = (x ^ (x >> 32)) & 0x1fffffULL;
  return static_cast<uint32_t>(x);
}

uint64_t Morton(uint32_t x, uint32_t y, uint32_t z) {
  return Spread3(x) | Spread3(y) << 1 | Spread3(z) << 2;
}

uint32_t Quantise(float p, double min_m, double scale, uint32_t qmax) {
  const double t = (static_cast<double>(p) - min_m) * scale;
  if (!(t > 0.0)) return 0;  // also NaN
  if (t >= static_cast<double>(qmax)) return qmax;
  return static_cast<uint32_t>(t + 0.5);
}

uint8_t QuantiseHeat(float heat, uint32_t heat_max) {
  if (!(heat > 0.0f)) return 0;
  if (heat >= 1.0f) return static_cast<uint8_t>(heat_max);
  return static_cast<uint8_t>(heat * static_cast<float>(heat_max) + 0.5f);
}

using Steps = std::array<uint32_t, 3>;

uint32_t FloatBits(float f) { return std::bit_cast<uint32_t>(f); }

// Zigzag of a byte read as a signed change: 0, 255 (-1), 1, 254 (-2) ... -> 0, 1, 2, 3 ...
uint8_t ZigZagByte(uint8_t change) {
  return static_cast<uint8_t>(change < 128 ? 2 * change : 2 * (256 - change) - 1);
}
uint8_t UnZigZagByte(uint8_t code) {
  return static_cast<uint8_t>(code % 2 == 0 ? code / 2 : 256 - (code + 1) / 2);
}

double StepOf(const AxisBox& b, size_t axis, uint32_t qmax) {
  return (b.max_m[axis] - b.min_m[axis]) / static_cast<double>(qmax);
}

// Whether a delta against a keyframe of `key_count` particles may use the kick from keyframe
// moves `from` to `to`: a positive amplitude, and at most kMaxKickDraws draws to sum them all.
bool KickUsable(double amplitude_m, uint64_t from, uint64_t to, size_t key_count) {
  return amplitude_m > 0.0 && to >= from &&
         (key_count == 0 || (to - from) <= kMaxKickDraws / key_count);
}

// The lattice offsets the turbulent kick predicts for the kept keyframe particles: for each
// kept[i], on axis a, the sum of its kicks over moves [keyframe's moves, to) in lattice steps,
// rounded, into (*out)[3 i + a]. Encoder and decoder compute it alike (integer sums, then one
// double product per value), so they agree on every machine. The sums are kept per keyframe
// particle between calls (`sums`, up to move sums->moves), so a stream adds one move's draws
// per frame, not every move since the keyframe; the caller checked KickUsable.
void KickOffsets(uint64_t seed, double amplitude_m, uint64_t keyframe_moves, uint64_t to,
                 const std::vector<uint32_t>& key_id, const std::vector<uint32_t>& kept,
                 const AxisBox& bounds, const Steps& steps, KickSums* sums,
                 std::vector<int64_t>* out) {
  const size_t key_count = key_id.size();
  if (!sums->valid || sums->seed != seed || sums->moves > to || sums->moves < keyframe_moves ||
      sums->units.size() != 3 * key_count) {
    sums->units.assign(3 * key_count, 0);
    sums->moves = keyframe_moves;
    sums->seed = seed;
    sums->valid = true;
  }
  int64_t* units = sums->units.data();
  for (; sums->moves < to; ++sums->moves) {
    const uint32_t prefix = rng::KickPrefix(seed, sums->moves);
    for (size_t k = 0; k < key_count; ++k) {
      for (uint32_t a = 0; a < 3; ++a) units[3 * k + a] += rng::KickUnits(prefix, key_id[k], a);
    }
  }
  std::array<double, 3> units_to_steps{};
  for (size_t a = 0; a < 3; ++a) {
    units_to_steps[a] = amplitude_m / rng::kKickUnitsPerAmplitude * static_cast<double>(steps[a]) /
                        (bounds.max_m[a] - bounds.min_m[a]);
  }
  out->resize(3 * kept.size());
  for (size_t i = 0; i < kept.size(); ++i) {
    for (size_t a = 0; a < 3; ++a) {
      // Bounded (and 0 where a degenerate box makes it infinite) so that adding it to a lattice
      // position cannot overflow; such offsets only arise from hostile bytes.
      const double v = static_cast<double>(units[3 * size_t{kept[i]} + a]) * units_to_steps[a];
      (*out)[3 * i + a] = std::isfinite(v) ? std::llround(std::clamp(v, -1e12, 1e12)) : 0;
    }
  }
}

double MaxErrorOf(const AxisBox& b, const Steps& steps) {
  double e = 0.0;
  for (size_t a = 0; a < 3; ++a) e = std::max(e, 0.5 * StepOf(b, a, steps[a]));
  return e;
}

// Finite, min < max, and within kMaxBoundsM, so that every dequantised position is a finite float.
bool BoxValid(const AxisBox& b) {
  for (size_t a = 0; a < 3; ++a) {
    if (!(b.min_m[a] >= -kMaxBoundsM && b.max_m[a] <= kMaxBoundsM && b.min_m[a] < b.max_m[a])) {
      return false;
    }
  }
  return true;
}

size_t AbsoluteBound(size_t n, bool ids, bool soot) {
  size_t b = 1 + n * (kMaxGapWidth + 1);
  if (ids) b += 10 + 1 + n * kMaxIdWidth;
  if (soot) b += n * 4;
  return b;
}

absl::Status PayloadLoss(absl::string_view what) {
  return absl::DataLossError(absl::StrCat("particles payload: ", what));
}

// Where a decoded absolute section goes.
struct QuantisedOut {
  uint32_t* qx;
  uint32_t* qy;
  uint32_t* qz;
  uint8_t* heat;
  uint32_t* id;
  uint32_t* soot;
};

absl::Status ReadAbsolute(ByteReader* r, size_t n, int bits, const Steps& steps, uint32_t heat_max,
                          bool has_ids, bool has_soot, uint32_t first_local_id,
                          const QuantisedOut& out) {
  uint8_t gap_width = 0;
  if (!r->ReadU8(&gap_width)) return PayloadLoss("truncated before the gap width");
  if (gap_width > kMaxGapWidth) {
    return PayloadLoss(absl::StrCat("gap width ", int{gap_width}, " exceeds ", kMaxGapWidth));
  }
  absl::Span<const uint8_t> gaps;
  absl::Span<const uint8_t> heat;
  if (!r->ReadSpan(n * gap_width, &gaps)) return PayloadLoss("truncated in the Morton gaps");
  if (!r->ReadSpan(n, &heat)) return PayloadLoss("truncated in the heat bytes");
  const uint64_t limit = uint64_t{1} << (3 * bits);
  uint64_t code = 0;
  uint8_t h = 0;
  for (size_t i = 0; i < n; ++i) {
    const uint64_t gap = ReadPlaneValue(gaps.data(), n, gap_width, i);
    if (gap >= limit || code + gap >= limit) {
      return PayloadLoss(absl::StrCat("particle ", i, ": Morton code beyond ", 3 * bits, " bits"));
    }
    code += gap;
    out.qx[i] = Compact3(code);
    out.qy[i] = Compact3(code >> 1);
    out.qz[i] = Compact3(code >> 2);
    if (out.qx[i] > steps[0] || out.qy[i] > steps[1] || out.qz[i] > steps[2]) {
      return PayloadLoss(absl::StrCat("particle ", i, ": position beyond the quantisation steps"));
    }
    h = static_cast<uint8_t>(h + heat[i]);
    if (h > heat_max) return PayloadLoss(absl::StrCat("particle ", i, ": heat ", int{h}, " exceeds ", heat_max));
    out.heat[i] = h;
  }
  if (has_ids) {
    uint64_t base = 0;
    uint8_t id_width = 0;
    if (!r->ReadVarint(&base) || !r->ReadU8(&id_width)) return PayloadLoss("truncated before the ids");
    if (base > std::numeric_limits<uint32_t>::max() || id_width > kMaxIdWidth) {
      return PayloadLoss(absl::StrCat("id base ", base, " or width ", int{id_width}, " out of range"));
    }
    absl::Span<const uint8_t> ids;
    if (!r->ReadSpan(n * id_width, &ids)) return PayloadLoss("truncated in the ids");
    for (size_t i = 0; i < n; ++i) {
      const uint64_t id = base + ReadPlaneValue(ids.data(), n, id_width, i);
      if (id > std::numeric_limits<uint32_t>::max()) {
        return PayloadLoss(absl::StrCat("particle ", i, ": id beyond 2^32 - 1"));
      }
      out.id[i] = static_cast<uint32_t>(id);
    }
  } else {
    for (size_t i = 0; i < n; ++i) out.id[i] = first_local_id + static_cast<uint32_t>(i);
  }
  if (has_soot) {
    absl::Span<const uint8_t> soot;
    if (!r->ReadSpan(n * 4, &soot)) return PayloadLoss("truncated in the soot");
    for (size_t i = 0; i < n; ++i) out.soot[i] = static_cast<uint32_t>(ReadPlaneValue(soot.data(), n, 4, i));
  }
  return absl::OkStatus();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Encoder

absl::StatusOr<ParticleEncoder> ParticleEncoder::Create(const ParticleEncoderOptions& options) {
  if (options.position_bits < kMinPositionBits || options.position_bits > kMaxPositionBits) {
    return absl::InvalidArgumentError(absl::StrCat("particle options.position_bits: ",
                                                   options.position_bits, " is not in [",
                                                   kMinPositionBits, ", ", kMaxPositionBits, "]"));
  }
  if (options.budget > static_cast<size_t>(kMaxParticles)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "particle options.budget: ", options.budget, " exceeds ", kMaxParticles));
  }
  if (!std::isfinite(options.max_position_error_m) || options.max_position_error_m < 0.0) {
    return absl::InvalidArgumentError(absl::StrCat("particle options.max_position_error_m: ",
                                                   options.max_position_error_m,
                                                   " is not finite and >= 0"));
  }
  if (options.heat_bits < 1 || options.heat_bits > 8) {
    return absl::InvalidArgumentError(
        absl::StrCat("particle options.heat_bits: ", options.heat_bits, " is not in [1, 8]"));
  }
  return ParticleEncoder(options);
}

ParticleEncoder::ParticleEncoder(const ParticleEncoderOptions& options)
    : options_(options),
      compressor_(options.zstd_level),
      heat_max_((uint32_t{1} << options.heat_bits) - 1) {}

bool ParticleEncoder::NeedsKeyframe(const ParticleInput& input) const {
  return !has_keyframe_ || !(input.bounds == keyframe_bounds_) ||
         keyframe_soot_ != !input.soot_kg.empty();
}

void ParticleEncoder::WriteAbsolute(std::vector<SortItem>* items, bool has_soot, ByteWriter* w) {
  std::sort(items->begin(), items->end(), [](const SortItem& a, const SortItem& b) {
    if (a.morton != b.morton) return a.morton < b.morton;
    if (a.id != b.id) return a.id < b.id;
    return a.index < b.index;
  });
  const size_t n = items->size();
  const SortItem* it = items->data();
  uint64_t max_gap = 0;
  for (size_t i = 0; i < n; ++i) max_gap = std::max(max_gap, it[i].morton - (i ? it[i - 1].morton : 0));
  const int gap_width = ByteWidth(max_gap);
  w->PutU8(static_cast<uint8_t>(gap_width));
  uint8_t* gaps = w->Extend(n * static_cast<size_t>(gap_width));
  for (int p = 0; p < gap_width; ++p) {
    uint8_t* plane = gaps + static_cast<size_t>(p) * n;
    for (size_t i = 0; i < n; ++i) {
      plane[i] = static_cast<uint8_t>((it[i].morton - (i ? it[i - 1].morton : 0)) >> (8 * p));
    }
  }
  const size_t gaps_start = w->size() - n * static_cast<size_t>(gap_width);
  for (int p = 1; p <= gap_width; ++p) ends_.push_back(gaps_start + static_cast<size_t>(p) * n);
  uint8_t* heat = w->Extend(n);
  uint8_t prev = 0;
  for (size_t i = 0; i < n; ++i) {
    const uint8_t h = heat_[it[i].index];
    heat[i] = static_cast<uint8_t>(h - prev);
    prev = h;
  }
  ends_.push_back(w->size());
  if (options_.include_ids) {
    uint32_t base = std::numeric_limits<uint32_t>::max();
    uint32_t top = 0;
    for (size_t i = 0; i < n; ++i) {
      base = std::min(base, it[i].id);
      top = std::max(top, it[i].id);
    }
    if (n == 0) base = top = 0;
    const int id_width = ByteWidth(top - base);
    w->PutVarint(base);
    w->PutU8(static_cast<uint8_t>(id_width));
    uint8_t* ids = w->Extend(n * static_cast<size_t>(id_width));
    for (int p = 0; p < id_width; ++p) {
      uint8_t* plane = ids + static_cast<size_t>(p) * n;
      for (size_t i = 0; i < n; ++i) plane[i] = static_cast<uint8_t>((it[i].id - base) >> (8 * p));
    }
    const size_t ids_start = w->size() - n * static_cast<size_t>(id_width);
    for (int p = 1; p <= id_width; ++p) ends_.push_back(ids_start + static_cast<size_t>(p) * n);
  }
  if (has_soot) {
    uint8_t* soot = w->Extend(n * 4);
    for (int p = 0; p < 4; ++p) {
      uint8_t* plane = soot + static_cast<size_t>(p) * n;
      for (size_t i = 0; i < n; ++i) plane[i] = static_cast<uint8_t>(soot_[it[i].index] >> (8 * p));
    }
    for (int p = 1; p <= 4; ++p) ends_.push_back(w->size() - n * static_cast<size_t>(4 - p));
  }
}

absl::Status ParticleEncoder::Encode(const ParticleInput& input, uint64_t tick, bool keyframe,
                                     smoke::v1::EncodedParticles* out) {
  const size_t n = input.x.size();
  if (input.y.size() != n || input.z.size() != n || input.heat.size() != n ||
      input.id.size() != n || (!input.soot_kg.empty() && input.soot_kg.size() != n)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "particles: arrays differ in length (x ", n, ", y ", input.y.size(), ", z ",
        input.z.size(), ", heat ", input.heat.size(), ", id ", input.id.size(), ", soot_kg ",
        input.soot_kg.size(), ")"));
  }
  if (n > std::numeric_limits<uint32_t>::max()) {
    return absl::InvalidArgumentError(absl::StrCat("particles: ", n, " exceed 2^32 - 1"));
  }
  if (!BoxValid(input.bounds)) {
    return absl::InvalidArgumentError("particles.bounds: not min < max within +-1e6 m on every axis");
  }
  if (!(input.kick.amplitude_m >= 0.0 && input.kick.amplitude_m <= kMaxKickAmplitudeM)) {
    return absl::InvalidArgumentError(absl::StrCat("particles.kick.amplitude_m: ",
                                                   input.kick.amplitude_m, " is not in [0, ",
                                                   kMaxKickAmplitudeM, "]"));
  }
  const bool has_soot = !input.soot_kg.empty();
  keyframe = keyframe || NeedsKeyframe(input);
  bool kick_used = false;  // the delta's residuals are against the kick's prediction

  subset_.Select(input.id, options_.budget, &selected_);
  const size_t m = selected_.size();
  if (m > static_cast<size_t>(kMaxParticles)) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "particles: ", m, " to send exceed the batch limit of ", kMaxParticles, "; set a budget"));
  }

  // The lattice: 2^bits - 1 steps per axis, or the fewest steps that meet the error bound.
  int bits = options_.position_bits;
  Steps steps{};
  const bool lattice = options_.max_position_error_m > 0.0;
  if (lattice) {
    uint32_t widest = 1;
    for (size_t a = 0; a < 3; ++a) {
      const double extent = input.bounds.max_m[a] - input.bounds.min_m[a];
      const double n_steps = std::max(1.0, std::ceil(extent / (2.0 * options_.max_position_error_m)));
      if (n_steps > static_cast<double>((uint32_t{1} << kMaxPositionBits) - 1)) {
        return absl::InvalidArgumentError(absl::StrCat(
            "particles: max_position_error_m ", options_.max_position_error_m, " over ", extent,
            " m needs more than ", kMaxPositionBits, " bits"));
      }
      steps[a] = static_cast<uint32_t>(n_steps);
      widest = std::max(widest, steps[a]);
    }
    bits = std::max(kMinPositionBits, static_cast<int>(std::bit_width(widest)));
  } else {
    steps.fill((uint32_t{1} << bits) - 1);
  }
  std::array<double, 3> scale{};
  for (size_t a = 0; a < 3; ++a) scale[a] = static_cast<double>(steps[a]) / (input.bounds.max_m[a] - input.bounds.min_m[a]);
  qx_.resize(m);
  qy_.resize(m);
  qz_.resize(m);
  heat_.resize(m);
  id_.resize(m);
  soot_.resize(has_soot ? m : 0);
  for (size_t j = 0; j < m; ++j) {
    const size_t i = selected_[j];
    qx_[j] = Quantise(input.x[i], input.bounds.min_m[0], scale[0], steps[0]);
    qy_[j] = Quantise(input.y[i], input.bounds.min_m[1], scale[1], steps[1]);
    qz_[j] = Quantise(input.z[i], input.bounds.min_m[2], scale[2], steps[2]);
    heat_[j] = QuantiseHeat(input.heat[i], heat_max_);
    id_[j] = input.id[i];
    if (has_soot) soot_[j] = FloatBits(input.soot_kg[i]);
  }

  ByteWriter w(&raw_);
  ends_.clear();
  items_.clear();
  size_t key_count = 0;
  if (keyframe) {
    items_.resize(m);
    for (size_t j = 0; j < m; ++j) items_[j] = {Morton(qx_[j], qy_[j], qz_[j]), id_[j], static_cast<uint32_t>(j)};
    WriteAbsolute(&items_, has_soot, &w);
  } else {
    key_count = key_qx_.size();
    slot_.assign(key_count, -1);
    for (size_t j = 0; j < m; ++j) {
      auto at = std::lower_bound(key_lookup_.begin(), key_lookup_.end(), uint64_t{id_[j]} << 32);
      bool kept = false;
      for (; at != key_lookup_.end() && (*at >> 32) == id_[j]; ++at) {
        const size_t k = static_cast<uint32_t>(*at);
        if (slot_[k] < 0) {
          slot_[k] = static_cast<int64_t>(j);
          kept = true;
          break;
        }
      }
      if (!kept) items_.push_back({Morton(qx_[j], qy_[j], qz_[j]), id_[j], static_cast<uint32_t>(j)});
    }
    uint8_t* mask = w.Extend((key_count + 7) / 8);
    kept_.clear();
    for (size_t k = 0; k < key_count; ++k) {
      if (slot_[k] >= 0) {
        mask[k / 8] = static_cast<uint8_t>(mask[k / 8] | 1u << (k % 8));
        kept_.push_back(static_cast<uint32_t>(k));
      }
    }
    const size_t kept = kept_.size();
    ends_.push_back(w.size());
    kick_used = options_.include_ids &&
                KickUsable(input.kick.amplitude_m, keyframe_moves_, input.kick.moves, key_count);
    if (kick_used) {
      KickOffsets(input.kick.seed, input.kick.amplitude_m, keyframe_moves_, input.kick.moves,
                  key_id_, kept_, input.bounds, steps, &kick_sums_, &kick_);
      // The residuals (and their neighbour differences) must fit the residual planes; a
      // prediction that far off (none seen) is dropped for this delta.
      const std::array<const std::vector<uint32_t>*, 3> now = {&qx_, &qy_, &qz_};
      const std::array<const std::vector<uint32_t>*, 3> then = {&key_qx_, &key_qy_, &key_qz_};
      constexpr int64_t kMaxPredictedResidual = int64_t{1} << 21;
      for (size_t i = 0; i < kept && kick_used; ++i) {
        const size_t k = kept_[i];
        for (size_t a = 0; a < 3; ++a) {
          const int64_t r = int64_t{(*now[a])[static_cast<size_t>(slot_[k])]} -
                            int64_t{(*then[a])[k]} - kick_[3 * i + a];
          if (r < -kMaxPredictedResidual || r > kMaxPredictedResidual) kick_used = false;
        }
      }
    }
    if (!kick_used) kick_.assign(3 * kept, 0);
    // Residuals per axis: each either as is, or as the difference from the previous kept
    // particle's (its neighbour along the curve; smoke moves coherently), whichever looks
    // cheaper. Then one joint byte per particle for the three zigzag codes when each is below
    // kJointBase (most of them: the byte's Huffman code in zstd gets close to the entropy of
    // the triple, where three skewed one-axis bytes cost a bit or more each), and the escaped
    // particles' codes in planes.
    planes_.resize(3 * kept);
    std::array<bool, 3> diff{};
    const std::array<const std::vector<uint32_t>*, 3> cur = {&qx_, &qy_, &qz_};
    const std::array<const std::vector<uint32_t>*, 3> key = {&key_qx_, &key_qy_, &key_qz_};
    for (size_t a = 0; a < 3; ++a) {
      uint32_t* zz = planes_.data() + a * kept;
      uint64_t plain_bits = 0;
      uint64_t diff_bits = 0;
      int64_t prev = 0;
      size_t at = 0;
      for (size_t i = 0; i < kept; ++i) {
        const size_t k = kept_[i];
        const int64_t r = int64_t{(*cur[a])[static_cast<size_t>(slot_[k])]} - int64_t{(*key[a])[k]} -
                          kick_[3 * i + a];
        plain_bits += static_cast<uint64_t>(std::bit_width(ZigZagEncode(r)));
        diff_bits += static_cast<uint64_t>(std::bit_width(ZigZagEncode(r - prev)));
        prev = r;
        zz[at++] = static_cast<uint32_t>(ZigZagEncode(r));
      }
      diff[a] = diff_bits < plain_bits;
      int64_t last = 0;
      for (size_t i = 0; i < kept; ++i) {
        const int64_t r = ZigZagDecode(zz[i]);
        if (diff[a]) zz[i] = static_cast<uint32_t>(ZigZagEncode(r - last));
        last = r;
      }
    }
    joint_.resize(kept);
    size_t escaped = 0;  // escaped codes are compacted to the front of each axis' array
    std::array<uint32_t*, 3> zz = {planes_.data(), planes_.data() + kept, planes_.data() + 2 * kept};
    for (size_t i = 0; i < kept; ++i) {
      if (zz[0][i] < kJointBase && zz[1][i] < kJointBase && zz[2][i] < kJointBase) {
        joint_[i] = static_cast<uint8_t>(zz[0][i] + kJointBase * (zz[1][i] + kJointBase * zz[2][i]));
      } else {
        joint_[i] = kJointEscape;
        for (size_t a = 0; a < 3; ++a) zz[a][escaped] = zz[a][i];
        ++escaped;
      }
    }
    std::array<int, 3> width{};
    for (size_t a = 0; a < 3; ++a) {
      uint32_t zmax = 0;
      for (size_t i = 0; i < escaped; ++i) zmax = std::max(zmax, zz[a][i]);
      width[a] = ByteWidth(zmax);
      w.PutU8(static_cast<uint8_t>((diff[a] ? kResidualNeighbour : kResidualPlain) << 4 | width[a]));
    }
    ends_.push_back(w.size());
    w.PutBytes(joint_);
    ends_.push_back(w.size());
    for (size_t a = 0; a < 3; ++a) {
      uint8_t* planes = w.Extend(escaped * static_cast<size_t>(width[a]));
      WritePlanes(zz[a], escaped, width[a], planes);
      for (int p = 0; p < width[a]; ++p) ends_.push_back(w.size() - escaped * static_cast<size_t>(width[a] - 1 - p));
    }
    // Heat changes: zigzag of the change (mod 256) as pair bytes; most are 0 or +-1.
    heat_codes_.resize(kept);
    size_t at = 0;
    for (size_t k = 0; k < key_count; ++k) {
      if (slot_[k] < 0) continue;
      const uint8_t change = static_cast<uint8_t>(heat_[static_cast<size_t>(slot_[k])] - key_heat_[k]);
      heat_codes_[at++] = ZigZagByte(change);
    }
    WritePairs(heat_codes_.data(), kept, &w, &ends_);
    if (has_soot) {
      uint32_t* x = planes_.data();  // reuse the x residual storage
      at = 0;
      for (size_t k = 0; k < key_count; ++k) {
        if (slot_[k] >= 0) x[at++] = soot_[static_cast<size_t>(slot_[k])] ^ key_soot_[k];
      }
      WritePlanes(x, kept, 4, w.Extend(kept * 4));
      for (int p = 1; p <= 4; ++p) ends_.push_back(w.size() - kept * static_cast<size_t>(4 - p));
    }
    WriteAbsolute(&items_, has_soot, &w);
  }

  out->Clear();
  out->set_format_version(kParticleFormatVersion);
  if (lattice) {
    out->set_steps_x(steps[0]);
    out->set_steps_y(steps[1]);
    out->set_steps_z(steps[2]);
  }
  if (heat_max_ != 255) out->set_heat_bits(static_cast<uint32_t>(options_.heat_bits));
  smoke::v1::Box* bounds = out->mutable_bounds();
  bounds->mutable_min_m()->set_x(input.bounds.min_m[0]);
  bounds->mutable_min_m()->set_y(input.bounds.min_m[1]);
  bounds->mutable_min_m()->set_z(input.bounds.min_m[2]);
  bounds->mutable_max_m()->set_x(input.bounds.max_m[0]);
  bounds->mutable_max_m()->set_y(input.bounds.max_m[1]);
  bounds->mutable_max_m()->set_z(input.bounds.max_m[2]);
  out->set_position_bits(static_cast<uint32_t>(bits));
  out->set_max_position_error_m(MaxErrorOf(input.bounds, steps));
  out->set_keyframe(keyframe);
  out->set_keyframe_tick(keyframe ? tick : keyframe_tick_);
  out->set_count(static_cast<uint32_t>(m));
  if (!keyframe) out->set_keyframe_count(static_cast<uint32_t>(key_count));
  out->set_has_ids(options_.include_ids);
  out->set_has_soot(has_soot);
  out->set_alive(n);
  out->set_weight(m > 0 ? static_cast<double>(n) / static_cast<double>(m) : 1.0);
  out->set_moves(input.kick.moves);
  out->set_kick_seed(input.kick.seed);
  // A keyframe states the kick for the deltas to come; a delta only when it used it.
  if (keyframe || kick_used) out->set_kick_amplitude_m(input.kick.amplitude_m);
  absl::Status s = compressor_.Compress(raw_, out->mutable_payload(), ends_);
  if (!s.ok()) return s;

  if (keyframe) {
    // The keyframe in curve order, as the decoder will hold it.
    has_keyframe_ = true;
    keyframe_tick_ = tick;
    keyframe_bounds_ = input.bounds;
    keyframe_soot_ = has_soot;
    keyframe_moves_ = input.kick.moves;
    kick_sums_.valid = false;
    key_qx_.resize(m);
    key_qy_.resize(m);
    key_qz_.resize(m);
    key_heat_.resize(m);
    key_id_.resize(m);
    key_soot_.resize(has_soot ? m : 0);
    key_lookup_.resize(m);
    for (size_t k = 0; k < m; ++k) {
      const uint32_t j = items_[k].index;
      key_qx_[k] = qx_[j];
      key_qy_[k] = qy_[j];
      key_qz_[k] = qz_[j];
      key_heat_[k] = heat_[j];
      key_id_[k] = id_[j];
      if (has_soot) key_soot_[k] = soot_[j];
      key_lookup_[k] = uint64_t{id_[j]} << 32 | k;
    }
    std::sort(key_lookup_.begin(), key_lookup_.end());
  }
  return absl::OkStatus();
}

// ---------------------------------------------------------------------------------------------
// Decoder

absl::Status ParticleDecoder::Decode(const smoke::v1::EncodedParticles& msg, DecodedParticles* out) {
  if (msg.format_version() < 1 || msg.format_version() > kParticleFormatVersion) {
    return absl::UnimplementedError(absl::StrCat("particles.format_version: ", msg.format_version(),
                                                 " is not supported (this decoder reads 1 to ",
                                                 kParticleFormatVersion, ")"));
  }
  AxisBox bounds;
  bounds.min_m = {msg.bounds().min_m().x(), msg.bounds().min_m().y(), msg.bounds().min_m().z()};
  bounds.max_m = {msg.bounds().max_m().x(), msg.bounds().max_m().y(), msg.bounds().max_m().z()};
  if (!BoxValid(bounds)) {
    return absl::DataLossError("particles.bounds: not min < max within +-1e6 m on every axis");
  }
  const int64_t bits64 = msg.position_bits();
  if (bits64 < kMinPositionBits || bits64 > kMaxPositionBits) {
    return absl::DataLossError(absl::StrCat("particles.position_bits: ", bits64, " is not in [",
                                            kMinPositionBits, ", ", kMaxPositionBits, "]"));
  }
  const int bits = static_cast<int>(bits64);
  const uint32_t bits_max = (uint32_t{1} << bits) - 1;
  Steps steps = {msg.steps_x(), msg.steps_y(), msg.steps_z()};
  if (steps == Steps{0, 0, 0}) {
    steps.fill(bits_max);
  } else if (msg.format_version() < 2) {
    return absl::DataLossError("particles.steps: set in a format 1 batch");
  } else {
    for (size_t a = 0; a < 3; ++a) {
      if (steps[a] < 1 || steps[a] > bits_max) {
        return absl::DataLossError(absl::StrCat("particles.steps: axis ", a, ": ", steps[a],
                                                " is not in [1, 2^", bits, " - 1]"));
      }
    }
  }
  const uint32_t heat_bits = msg.heat_bits() == 0 ? 8 : msg.heat_bits();
  if (heat_bits > 8 || (msg.heat_bits() != 0 && msg.format_version() < 2)) {
    return absl::DataLossError(absl::StrCat("particles.heat_bits: ", msg.heat_bits(),
                                            " is not in [1, 8] (format 2) or 0"));
  }
  const uint32_t heat_max = (uint32_t{1} << heat_bits) - 1;
  if (!std::isfinite(msg.max_position_error_m()) || msg.max_position_error_m() < 0.0) {
    return absl::DataLossError("particles.max_position_error_m: not finite and >= 0");
  }
  if (!std::isfinite(msg.weight()) || msg.weight() < 0.0) {
    return absl::DataLossError("particles.weight: not finite and >= 0");
  }
  const size_t count = msg.count();
  if (static_cast<int64_t>(count) > limits_.max_particles) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "particles.count: ", count, " exceeds this decoder's limit of ", limits_.max_particles));
  }
  const bool has_ids = msg.has_ids();
  const bool has_soot = msg.has_soot();
  const size_t key_count = key_qx_.size();
  const bool v3 = msg.format_version() >= 3;
  const double kick_amplitude_m = v3 ? msg.kick_amplitude_m() : 0.0;
  if (!(kick_amplitude_m >= 0.0 && kick_amplitude_m <= kMaxKickAmplitudeM)) {
    return absl::DataLossError(absl::StrCat("particles.kick_amplitude_m: ", kick_amplitude_m,
                                            " is not in [0, ", kMaxKickAmplitudeM, "]"));
  }
  const uint64_t moves = v3 ? msg.moves() : 0;
  if (!msg.keyframe()) {
    if (!has_keyframe_ || keyframe_tick_ != msg.keyframe_tick()) {
      return absl::FailedPreconditionError(absl::StrCat(
          "particles: the delta needs the keyframe of tick ", msg.keyframe_tick(), "; this decoder ",
          has_keyframe_ ? absl::StrCat("holds the keyframe of tick ", keyframe_tick_)
                        : std::string("holds no keyframe")));
    }
    if (!(bounds == keyframe_bounds_) || bits != keyframe_bits_ || steps != keyframe_steps_ ||
        heat_max != keyframe_heat_max_ || has_ids != keyframe_ids_ || has_soot != keyframe_soot_) {
      return absl::DataLossError(absl::StrCat(
          "particles: the delta's bounds, bits, steps, heat bits, ids or soot differ from its "
          "keyframe (tick ",
          keyframe_tick_, ")"));
    }
    if (msg.keyframe_count() != key_count) {
      return absl::DataLossError(absl::StrCat("particles.keyframe_count: ", msg.keyframe_count(),
                                              ", the keyframe of tick ", keyframe_tick_, " has ",
                                              key_count));
    }
  }

  size_t bound = AbsoluteBound(count, has_ids, has_soot);
  if (!msg.keyframe()) {
    const size_t kept_max = std::min(key_count, count);
    bound += (key_count + 7) / 8 + 3 + 2 + kept_max * (3 * kMaxResidualWidth + 3 + (has_soot ? 4 : 0));
  }
  absl::Status s = decompressor_.Decompress(msg.payload(), bound, &raw_);
  if (!s.ok()) return absl::Status(s.code(), absl::StrCat("particles payload: ", s.message()));
  ByteReader r(raw_);

  qx_.resize(count);
  qy_.resize(count);
  qz_.resize(count);
  heat_.resize(count);
  id_.resize(count);
  soot_.resize(has_soot ? count : 0);
  size_t kept = 0;
  if (!msg.keyframe()) {
    absl::Span<const uint8_t> mask;
    if (!r.ReadSpan((key_count + 7) / 8, &mask)) return PayloadLoss("truncated in the kept mask");
    for (uint8_t byte : mask) kept += static_cast<size_t>(std::popcount(byte));
    if (key_count % 8 != 0 && (mask[mask.size() - 1] >> (key_count % 8)) != 0) {
      return PayloadLoss("kept mask has bits set beyond the keyframe's particles");
    }
    if (kept > count) {
      return PayloadLoss(absl::StrCat("kept mask marks ", kept, " particles, the batch has ", count));
    }
    std::array<uint8_t, 3> width{};
    std::array<uint8_t, 3> mode{};
    for (size_t a = 0; a < 3; ++a) {
      uint8_t mode_width = 0;
      if (!r.ReadU8(&mode_width)) return PayloadLoss("truncated before the residual widths");
      mode[a] = static_cast<uint8_t>(mode_width >> 4);
      width[a] = static_cast<uint8_t>(mode_width & 0x0f);
      if (mode[a] > kResidualNeighbour) {
        return PayloadLoss(absl::StrCat("residual mode ", int{mode[a]}, " is unknown"));
      }
      if (width[a] > kMaxResidualWidth) {
        return PayloadLoss(absl::StrCat("residual width ", int{width[a]}, " exceeds ", kMaxResidualWidth));
      }
    }
    // Format 1: every kept particle's codes in the planes. Format 2: a joint byte each, and the
    // escaped particles' codes in the planes.
    const bool joint = msg.format_version() >= 2;
    absl::Span<const uint8_t> joint_bytes;
    size_t in_planes = kept;
    if (joint) {
      if (!r.ReadSpan(kept, &joint_bytes)) return PayloadLoss("truncated in the joint residuals");
      in_planes = 0;
      for (uint8_t b : joint_bytes) {
        if (b == kJointEscape) {
          ++in_planes;
        } else if (b >= kJointBase * kJointBase * kJointBase) {
          return PayloadLoss(absl::StrCat("joint residual byte ", int{b}, " is not a code"));
        }
      }
    }
    std::array<absl::Span<const uint8_t>, 3> planes;
    for (size_t a = 0; a < 3; ++a) {
      if (!r.ReadSpan(in_planes * width[a], &planes[a])) return PayloadLoss("truncated in the residuals");
    }
    absl::Span<const uint8_t> heat;
    absl::Span<const uint8_t> soot;
    if (joint) {  // format 2: pair bytes of the zigzag changes
      heat_codes_.resize(kept);
      if (!ReadPairs(&r, kept, heat_codes_.data())) return PayloadLoss("truncated or bad in the heat changes");
      for (uint8_t& c : heat_codes_) c = UnZigZagByte(c);
      heat = heat_codes_;
    } else if (!r.ReadSpan(kept, &heat)) {
      return PayloadLoss("truncated in the heat changes");
    }
    if (has_soot && !r.ReadSpan(kept * 4, &soot)) return PayloadLoss("truncated in the soot changes");
    // The kick's prediction, when the delta used it (it needs the ids to draw each kick).
    kept_.clear();
    for (size_t k = 0; k < key_count; ++k) {
      if (mask[k / 8] >> (k % 8) & 1) kept_.push_back(static_cast<uint32_t>(k));
    }
    if (kick_amplitude_m > 0.0 && has_ids) {
      if (!KickUsable(kick_amplitude_m, keyframe_moves_, moves, key_count)) {
        return absl::DataLossError(absl::StrCat(
            "particles.moves: ", moves, " from the keyframe's ", keyframe_moves_, " for ",
            key_count, " particles is not a kick this decoder draws (before the keyframe, or "
            "over ", kMaxKickDraws, " draws)"));
      }
      KickOffsets(msg.kick_seed(), kick_amplitude_m, keyframe_moves_, moves, key_id_, kept_,
                  bounds, steps, &kick_sums_, &kick_);
    } else {
      kick_.assign(3 * kept, 0);
    }
    const std::array<uint32_t*, 3> q = {qx_.data(), qy_.data(), qz_.data()};
    const std::array<const uint32_t*, 3> kq = {key_qx_.data(), key_qy_.data(), key_qz_.data()};
    const uint8_t* joint_data = joint_bytes.data();
    size_t at = 0;
    size_t escaped = 0;
    std::array<int64_t, 3> prev{};
    for (size_t k = 0; k < key_count; ++k) {
      if ((mask[k / 8] >> (k % 8) & 1) == 0) continue;
      uint64_t code[3];  // (not zero-filled: both branches set all three)
      if (joint && joint_data[at] != kJointEscape) {
        const uint32_t b = joint_data[at];
        code[0] = b % kJointBase;
        code[1] = b / kJointBase % kJointBase;
        code[2] = b / (kJointBase * kJointBase);
      } else {
        const size_t row = joint ? escaped++ : at;
        for (size_t a = 0; a < 3; ++a) code[a] = ReadPlaneValue(planes[a].data(), in_planes, width[a], row);
      }
      for (size_t a = 0; a < 3; ++a) {
        int64_t res = ZigZagDecode(code[a]);
        if (mode[a] == kResidualNeighbour) res += prev[a];
        prev[a] = res;
        const int64_t v = int64_t{kq[a][k]} + kick_[3 * at + a] + res;
        if (v < 0 || v > int64_t{steps[a]}) {
          return PayloadLoss(absl::StrCat("keyframe particle ", k, ": position outside ", bits, " bits"));
        }
        q[a][at] = static_cast<uint32_t>(v);
      }
      heat_[at] = static_cast<uint8_t>(key_heat_[k] + heat[at]);
      if (heat_[at] > heat_max) {
        return PayloadLoss(absl::StrCat("keyframe particle ", k, ": heat ", int{heat_[at]}, " exceeds ", heat_max));
      }
      id_[at] = has_ids ? key_id_[k] : static_cast<uint32_t>(k);
      if (has_soot) soot_[at] = key_soot_[k] ^ static_cast<uint32_t>(ReadPlaneValue(soot.data(), kept, 4, at));
      ++at;
    }
  }
  const QuantisedOut dst{qx_.data() + kept, qy_.data() + kept, qz_.data() + kept,
                         heat_.data() + kept, id_.data() + kept,
                         has_soot ? soot_.data() + kept : nullptr};
  s = ReadAbsolute(&r, count - kept, bits, steps, heat_max, has_ids, has_soot,
                   static_cast<uint32_t>(msg.keyframe() ? 0 : key_count), dst);
  if (!s.ok()) return s;
  if (r.remaining() != 0) return PayloadLoss(absl::StrCat(r.remaining(), " trailing bytes"));

  // Dequantise.
  const std::array<double, 3> step = {StepOf(bounds, 0, steps[0]), StepOf(bounds, 1, steps[1]),
                                      StepOf(bounds, 2, steps[2])};
  const float heat_scale = 1.0f / static_cast<float>(heat_max);
  out->x.resize(count);
  out->y.resize(count);
  out->z.resize(count);
  out->heat.resize(count);
  out->id.assign(id_.begin(), id_.end());
  out->soot_kg.resize(has_soot ? count : 0);
  for (size_t i = 0; i < count; ++i) {
    out->x[i] = static_cast<float>(bounds.min_m[0] + static_cast<double>(qx_[i]) * step[0]);
    out->y[i] = static_cast<float>(bounds.min_m[1] + static_cast<double>(qy_[i]) * step[1]);
    out->z[i] = static_cast<float>(bounds.min_m[2] + static_cast<double>(qz_[i]) * step[2]);
    out->heat[i] = std::min(1.0f, static_cast<float>(heat_[i]) * heat_scale);
    if (has_soot) out->soot_kg[i] = std::bit_cast<float>(soot_[i]);
  }
  out->keyframe = msg.keyframe();
  out->keyframe_tick = msg.keyframe_tick();
  out->bounds = bounds;
  out->position_bits = bits;
  out->steps = steps;
  out->heat_bits = static_cast<int>(heat_bits);
  out->max_position_error_m = msg.max_position_error_m();
  out->alive = msg.alive();
  out->weight = msg.weight();
  out->has_ids = has_ids;
  out->has_soot = has_soot;
  out->moves = moves;

  if (msg.keyframe()) {
    has_keyframe_ = true;
    keyframe_tick_ = msg.keyframe_tick();
    keyframe_moves_ = moves;
    kick_sums_.valid = false;
    keyframe_bounds_ = bounds;
    keyframe_bits_ = bits;
    keyframe_steps_ = steps;
    keyframe_heat_max_ = heat_max;
    keyframe_ids_ = has_ids;
    keyframe_soot_ = has_soot;
    key_qx_.swap(qx_);
    key_qy_.swap(qy_);
    key_qz_.swap(qz_);
    key_heat_.swap(heat_);
    key_id_.swap(id_);
    key_soot_.swap(soot_);
  }
  return absl::OkStatus();
}

}  // namespace smoke::codec
