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
//              per axis u8 (mode << 4 | width): mode 0 r = q - keyframe q - kick prediction,
//                mode 1 r minus the previous kept particle's
//              joint residuals, one byte per kept particle; then per axis `width` planes of
//                the zigzag codes of the escaped particles
//              heat changes: pair bytes of zigzag((h - keyframe h) mod 256)
//              soot (if present): 4 planes of (float bits XOR keyframe float bits)
//              absolute section for the count - kept new particles
//   absolute:  u8 gap width; planes of the Morton-code gaps (first gap from 0)
//              heat (h - previous h) mod 256, one byte each
//              ids (if present): varint base; u8 width; planes of (id - base)
//              soot (if present): 4 planes of the float bits
constexpr int kMaxResidualWidth = 3;  // zigzag of a difference of two 20-bit residuals
constexpr uint8_t kResidualPlain = 0;  // q - keyframe q
constexpr uint8_t kResidualNeighbour = 1;  // that minus the previous kept particle's
// Joint residuals: one byte per kept particle, x + 6 (y + 6 z) of the three zigzag codes when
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
    if (h > heat_max) {
      return PayloadLoss(absl::StrCat("particle ", i, ": heat ", int{h}, " exceeds ", heat_max));
    }
    out.heat[i] = h;
  }
  if (has_ids) {
    uint64_t base = 0;
    uint8_t id_width = 0;
    if (!r->ReadVarint(&base) || !r->ReadU8(&id_width)) {
      return PayloadLoss("truncated before the ids");
    }
    if (base > std::numeric_limits<uint32_t>::max() || id_width > kMaxIdWidth) {
      return PayloadLoss(
          absl::StrCat("id base ", base, " or width ", int{id_width}, " out of range"));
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
    for (size_t i = 0; i < n; ++i) {
      out.soot[i] = static_cast<uint32_t>(ReadPlaneValue(soot.data(), n, 4, i));
    }
  }
  return absl::OkStatus();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Encoder: a pipeline of stages.
//   1. input         CheckParticleInput, then the budget's subset (particle_subset.h)
//   2. quantisation  LatticeOf, QuantiseSelected: positions on the lattice, heat, soot bits
//   3. keyframe      WriteAbsolute: Morton order, gaps, heat, ids, soot
//      delta         WriteDelta: MatchKeyframe (kept and new particles), WriteKeptMask,
//                    PredictKicks (the turbulent kick's prediction), ResidualCodes and
//                    WriteJointResiduals, WriteHeatChanges, WriteSootChanges, then the new
//                    particles as WriteAbsolute
//   4. header        WriteFields: the message's fields
//   5. entropy       zstd, one block per payload stream (zstd_block.h)
//   6. state         KeepKeyframe: a keyframe as the decoder will hold it

namespace {

absl::Status CheckParticleInput(const ParticleInput& input) {
  const size_t n = input.x.size();
  if (input.y.size() != n || input.z.size() != n || input.heat.size() != n ||
      input.id.size() != n || (!input.soot_kg.empty() && input.soot_kg.size() != n)) {
    return absl::InvalidArgumentError(
        absl::StrCat("particles: arrays differ in length (x ", n, ", y ", input.y.size(), ", z ",
                     input.z.size(), ", heat ", input.heat.size(), ", id ", input.id.size(),
                     ", soot_kg ", input.soot_kg.size(), ")"));
  }
  if (n > std::numeric_limits<uint32_t>::max()) {
    return absl::InvalidArgumentError(absl::StrCat("particles: ", n, " exceed 2^32 - 1"));
  }
  if (!BoxValid(input.bounds)) {
    return absl::InvalidArgumentError(
        "particles.bounds: not min < max within +-1e6 m on every axis");
  }
  if (!(input.kick.amplitude_m >= 0.0 && input.kick.amplitude_m <= kMaxKickAmplitudeM)) {
    return absl::InvalidArgumentError(
        absl::StrCat("particles.kick.amplitude_m: ", input.kick.amplitude_m, " is not in [0, ",
                     kMaxKickAmplitudeM, "]"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<ParticleEncoder> ParticleEncoder::Create(const ParticleEncoderOptions& options) {
  if (options.position_bits < kMinPositionBits || options.position_bits > kMaxPositionBits) {
    return absl::InvalidArgumentError(
        absl::StrCat("particle options.position_bits: ", options.position_bits, " is not in [",
                     kMinPositionBits, ", ", kMaxPositionBits, "]"));
  }
  if (options.budget > static_cast<size_t>(kMaxParticles)) {
    return absl::InvalidArgumentError(
        absl::StrCat("particle options.budget: ", options.budget, " exceeds ", kMaxParticles));
  }
  if (!std::isfinite(options.max_position_error_m) || options.max_position_error_m < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("particle options.max_position_error_m: ", options.max_position_error_m,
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

absl::Status ParticleEncoder::Encode(const ParticleInput& input, uint64_t tick, bool keyframe,
                                     smoke::v1::EncodedParticles* out) {
  absl::Status s = CheckParticleInput(input);
  if (!s.ok()) return s;
  const bool has_soot = !input.soot_kg.empty();
  keyframe = keyframe || NeedsKeyframe(input);
  subset_.Select(input.id, options_.budget, &selected_);
  if (selected_.size() > static_cast<size_t>(kMaxParticles)) {
    return absl::ResourceExhaustedError(absl::StrCat("particles: ", selected_.size(),
                                                     " to send exceed the batch limit of ",
                                                     kMaxParticles, "; set a budget"));
  }
  absl::StatusOr<Lattice> lattice = LatticeOf(input.bounds);
  if (!lattice.ok()) return lattice.status();
  QuantiseSelected(input, lattice->steps);
  ByteWriter w(&raw_);
  ends_.clear();
  items_.clear();
  bool kick_used = false;  // the delta's residuals are against the kick's prediction
  if (keyframe) {
    items_.resize(selected_.size());
    for (size_t j = 0; j < items_.size(); ++j) {
      items_[j] = {Morton(qx_[j], qy_[j], qz_[j]), id_[j], static_cast<uint32_t>(j)};
    }
    WriteAbsolute(&items_, has_soot, &w);
  } else {
    kick_used = WriteDelta(input, lattice->steps, has_soot, &w);
  }
  WriteFields(input, *lattice, tick, keyframe, kick_used, out);
  s = compressor_.Compress(raw_, out->mutable_payload(), ends_);
  if (!s.ok()) return s;
  if (keyframe) KeepKeyframe(input, tick, has_soot);
  return absl::OkStatus();
}

absl::StatusOr<ParticleEncoder::Lattice> ParticleEncoder::LatticeOf(const AxisBox& bounds) const {
  Lattice l{options_.position_bits, {}, options_.max_position_error_m > 0.0};
  if (!l.per_axis) {
    l.steps.fill((uint32_t{1} << l.bits) - 1);
    return l;
  }
  // The fewest steps per axis that meet the error bound.
  uint32_t widest = 1;
  for (size_t a = 0; a < 3; ++a) {
    const double extent = bounds.max_m[a] - bounds.min_m[a];
    const double n_steps = std::max(1.0, std::ceil(extent / (2.0 * options_.max_position_error_m)));
    if (n_steps > static_cast<double>((uint32_t{1} << kMaxPositionBits) - 1)) {
      return absl::InvalidArgumentError(
          absl::StrCat("particles: max_position_error_m ", options_.max_position_error_m, " over ",
                       extent, " m needs more than ", kMaxPositionBits, " bits"));
    }
    l.steps[a] = static_cast<uint32_t>(n_steps);
    widest = std::max(widest, l.steps[a]);
  }
  l.bits = std::max(kMinPositionBits, static_cast<int>(std::bit_width(widest)));
  return l;
}

void ParticleEncoder::QuantiseSelected(const ParticleInput& input, const Steps& steps) {
  std::array<double, 3> scale{};
  for (size_t a = 0; a < 3; ++a) {
    scale[a] = static_cast<double>(steps[a]) / (input.bounds.max_m[a] - input.bounds.min_m[a]);
  }
  const size_t m = selected_.size();
  const bool has_soot = !input.soot_kg.empty();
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
  for (size_t i = 0; i < n; ++i) {
    max_gap = std::max(max_gap, it[i].morton - (i ? it[i - 1].morton : 0));
  }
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
  if (options_.include_ids) WriteIds(it, n, w);
  if (has_soot) {
    uint8_t* soot = w->Extend(n * 4);
    for (int p = 0; p < 4; ++p) {
      uint8_t* plane = soot + static_cast<size_t>(p) * n;
      for (size_t i = 0; i < n; ++i) plane[i] = static_cast<uint8_t>(soot_[it[i].index] >> (8 * p));
    }
    for (int p = 1; p <= 4; ++p) ends_.push_back(w->size() - n * static_cast<size_t>(4 - p));
  }
}

void ParticleEncoder::WriteIds(const SortItem* it, size_t n, ByteWriter* w) {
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

bool ParticleEncoder::WriteDelta(const ParticleInput& input, const Steps& steps, bool has_soot,
                                 ByteWriter* w) {
  MatchKeyframe();
  WriteKeptMask(w);
  const bool kick_used = PredictKicks(input, steps);
  WriteJointResiduals(ResidualCodes(), w);
  WriteHeatChanges(w);
  if (has_soot) WriteSootChanges(w);
  WriteAbsolute(&items_, has_soot, w);
  return kick_used;
}

void ParticleEncoder::MatchKeyframe() {
  slot_.assign(key_qx_.size(), -1);
  for (size_t j = 0; j < selected_.size(); ++j) {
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
}

void ParticleEncoder::WriteKeptMask(ByteWriter* w) {
  const size_t key_count = slot_.size();
  uint8_t* mask = w->Extend((key_count + 7) / 8);
  kept_.clear();
  for (size_t k = 0; k < key_count; ++k) {
    if (slot_[k] >= 0) {
      mask[k / 8] = static_cast<uint8_t>(mask[k / 8] | 1u << (k % 8));
      kept_.push_back(static_cast<uint32_t>(k));
    }
  }
  ends_.push_back(w->size());
}

bool ParticleEncoder::PredictKicks(const ParticleInput& input, const Steps& steps) {
  const size_t kept = kept_.size();
  bool kick_used = options_.include_ids && KickUsable(input.kick.amplitude_m, keyframe_moves_,
                                                      input.kick.moves, key_qx_.size());
  if (kick_used) {
    KickOffsets(input.kick.seed, input.kick.amplitude_m, keyframe_moves_, input.kick.moves, key_id_,
                kept_, input.bounds, steps, &kick_sums_, &kick_);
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
  return kick_used;
}

std::array<bool, 3> ParticleEncoder::ResidualCodes() {
  // Per axis, each residual either as is, or as the difference from the previous kept
  // particle's (its neighbour along the curve; smoke moves coherently), whichever looks cheaper.
  const size_t kept = kept_.size();
  planes_.resize(3 * kept);
  std::array<bool, 3> neighbour{};
  const std::array<const std::vector<uint32_t>*, 3> cur = {&qx_, &qy_, &qz_};
  const std::array<const std::vector<uint32_t>*, 3> key = {&key_qx_, &key_qy_, &key_qz_};
  for (size_t a = 0; a < 3; ++a) {
    uint32_t* zz = planes_.data() + a * kept;
    uint64_t plain_bits = 0;
    uint64_t diff_bits = 0;
    int64_t prev = 0;
    for (size_t i = 0; i < kept; ++i) {
      const size_t k = kept_[i];
      const int64_t r = int64_t{(*cur[a])[static_cast<size_t>(slot_[k])]} - int64_t{(*key[a])[k]} -
                        kick_[3 * i + a];
      plain_bits += static_cast<uint64_t>(std::bit_width(ZigZagEncode(r)));
      diff_bits += static_cast<uint64_t>(std::bit_width(ZigZagEncode(r - prev)));
      prev = r;
      zz[i] = static_cast<uint32_t>(ZigZagEncode(r));
    }
    neighbour[a] = diff_bits < plain_bits;
    if (!neighbour[a]) continue;
    int64_t last = 0;
    for (size_t i = 0; i < kept; ++i) {
      const int64_t r = ZigZagDecode(zz[i]);
      zz[i] = static_cast<uint32_t>(ZigZagEncode(r - last));
      last = r;
    }
  }
  return neighbour;
}

void ParticleEncoder::WriteJointResiduals(const std::array<bool, 3>& neighbour, ByteWriter* w) {
  // One joint byte per particle for the three zigzag codes when each is below kJointBase (most
  // of them: the byte's Huffman code in zstd gets close to the entropy of the triple, where
  // three skewed one-axis bytes cost a bit or more each), and the escaped particles' codes in
  // planes.
  const size_t kept = kept_.size();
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
    const uint8_t mode = neighbour[a] ? kResidualNeighbour : kResidualPlain;
    w->PutU8(static_cast<uint8_t>(mode << 4 | width[a]));
  }
  ends_.push_back(w->size());
  w->PutBytes(joint_);
  ends_.push_back(w->size());
  for (size_t a = 0; a < 3; ++a) {
    const size_t bytes = escaped * static_cast<size_t>(width[a]);
    WritePlanes(zz[a], escaped, width[a], w->Extend(bytes));
    for (int p = 0; p < width[a]; ++p) {
      ends_.push_back(w->size() - escaped * static_cast<size_t>(width[a] - 1 - p));
    }
  }
}

void ParticleEncoder::WriteHeatChanges(ByteWriter* w) {
  // Zigzag of the change (mod 256) as pair bytes; most are 0 or +-1.
  heat_codes_.resize(kept_.size());
  for (size_t i = 0; i < kept_.size(); ++i) {
    const size_t k = kept_[i];
    const uint8_t change =
        static_cast<uint8_t>(heat_[static_cast<size_t>(slot_[k])] - key_heat_[k]);
    heat_codes_[i] = ZigZagByte(change);
  }
  WritePairs(heat_codes_.data(), kept_.size(), w, &ends_);
}

void ParticleEncoder::WriteSootChanges(ByteWriter* w) {
  const size_t kept = kept_.size();
  uint32_t* x = planes_.data();  // reuses the x residual storage
  for (size_t i = 0; i < kept; ++i) {
    const size_t k = kept_[i];
    x[i] = soot_[static_cast<size_t>(slot_[k])] ^ key_soot_[k];
  }
  WritePlanes(x, kept, 4, w->Extend(kept * 4));
  for (int p = 1; p <= 4; ++p) ends_.push_back(w->size() - kept * static_cast<size_t>(4 - p));
}

void ParticleEncoder::WriteFields(const ParticleInput& input, const Lattice& lattice, uint64_t tick,
                                  bool keyframe, bool kick_used,
                                  smoke::v1::EncodedParticles* out) const {
  const size_t n = input.x.size();
  const size_t m = selected_.size();
  out->Clear();
  out->set_format_version(kParticleFormatVersion);
  if (lattice.per_axis) {
    out->set_steps_x(lattice.steps[0]);
    out->set_steps_y(lattice.steps[1]);
    out->set_steps_z(lattice.steps[2]);
  }
  if (heat_max_ != 255) out->set_heat_bits(static_cast<uint32_t>(options_.heat_bits));
  smoke::v1::Box* bounds = out->mutable_bounds();
  bounds->mutable_min_m()->set_x(input.bounds.min_m[0]);
  bounds->mutable_min_m()->set_y(input.bounds.min_m[1]);
  bounds->mutable_min_m()->set_z(input.bounds.min_m[2]);
  bounds->mutable_max_m()->set_x(input.bounds.max_m[0]);
  bounds->mutable_max_m()->set_y(input.bounds.max_m[1]);
  bounds->mutable_max_m()->set_z(input.bounds.max_m[2]);
  out->set_position_bits(static_cast<uint32_t>(lattice.bits));
  out->set_max_position_error_m(MaxErrorOf(input.bounds, lattice.steps));
  out->set_keyframe(keyframe);
  out->set_keyframe_tick(keyframe ? tick : keyframe_tick_);
  out->set_count(static_cast<uint32_t>(m));
  if (!keyframe) out->set_keyframe_count(static_cast<uint32_t>(key_qx_.size()));
  out->set_has_ids(options_.include_ids);
  out->set_has_soot(!input.soot_kg.empty());
  out->set_alive(n);
  out->set_weight(m > 0 ? static_cast<double>(n) / static_cast<double>(m) : 1.0);
  out->set_moves(input.kick.moves);
  out->set_kick_seed(input.kick.seed);
  // A keyframe states the kick for the deltas to come; a delta only when it used it.
  if (keyframe || kick_used) out->set_kick_amplitude_m(input.kick.amplitude_m);
}

void ParticleEncoder::KeepKeyframe(const ParticleInput& input, uint64_t tick, bool has_soot) {
  // The keyframe in curve order, as the decoder will hold it.
  const size_t m = items_.size();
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

// ---------------------------------------------------------------------------------------------
// Decoder: the one reader of format kParticleFormatVersion, a pipeline of stages.
//   1. fields        ReadBatch, CheckAgainstKeyframe: the message's fields
//   2. entropy       zstd, within the bound the fields allow (PayloadBound)
//   3. delta         ReadDelta: the kept mask, residual modes, joint residuals and their escape
//                    planes, heat and soot changes, PredictKicks, then ApplyDelta
//   4. new / key     ReadAbsolute: Morton gaps, heat, ids, soot
//   5. output        Dequantise, and a keyframe becomes the decoder's keyframe

namespace {

// The most raw payload bytes a batch of `count` particles against a keyframe of `key_count`
// (0 for a keyframe) can hold, before decompressing.
size_t PayloadBound(size_t count, size_t key_count, bool keyframe, bool ids, bool soot) {
  size_t bound = AbsoluteBound(count, ids, soot);
  if (!keyframe) {
    const size_t kept_max = std::min(key_count, count);
    bound += (key_count + 7) / 8 + 3 + 2 + kept_max * (3 * kMaxResidualWidth + 3 + (soot ? 4 : 0));
  }
  return bound;
}

absl::Status ReadKeptMask(ByteReader* r, size_t key_count, size_t count,
                          absl::Span<const uint8_t>* mask, size_t* kept) {
  if (!r->ReadSpan((key_count + 7) / 8, mask)) return PayloadLoss("truncated in the kept mask");
  *kept = 0;
  for (uint8_t byte : *mask) *kept += static_cast<size_t>(std::popcount(byte));
  if (key_count % 8 != 0 && ((*mask)[mask->size() - 1] >> (key_count % 8)) != 0) {
    return PayloadLoss("kept mask has bits set beyond the keyframe's particles");
  }
  if (*kept > count) {
    return PayloadLoss(
        absl::StrCat("kept mask marks ", *kept, " particles, the batch has ", count));
  }
  return absl::OkStatus();
}

absl::Status ReadResidualModes(ByteReader* r, std::array<uint8_t, 3>* mode,
                               std::array<uint8_t, 3>* width) {
  for (size_t a = 0; a < 3; ++a) {
    uint8_t mode_width = 0;
    if (!r->ReadU8(&mode_width)) return PayloadLoss("truncated before the residual widths");
    (*mode)[a] = static_cast<uint8_t>(mode_width >> 4);
    (*width)[a] = static_cast<uint8_t>(mode_width & 0x0f);
    if ((*mode)[a] > kResidualNeighbour) {
      return PayloadLoss(absl::StrCat("residual mode ", int{(*mode)[a]}, " is unknown"));
    }
    if ((*width)[a] > kMaxResidualWidth) {
      return PayloadLoss(
          absl::StrCat("residual width ", int{(*width)[a]}, " exceeds ", kMaxResidualWidth));
    }
  }
  return absl::OkStatus();
}

// The joint residual bytes of `kept` particles; `*escaped` counts those whose codes are in the
// escape planes.
absl::Status ReadJointBytes(ByteReader* r, size_t kept, absl::Span<const uint8_t>* joint,
                            size_t* escaped) {
  if (!r->ReadSpan(kept, joint)) return PayloadLoss("truncated in the joint residuals");
  *escaped = 0;
  for (uint8_t b : *joint) {
    if (b == kJointEscape) {
      ++*escaped;
    } else if (b >= kJointBase * kJointBase * kJointBase) {
      return PayloadLoss(absl::StrCat("joint residual byte ", int{b}, " is not a code"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ParticleDecoder::Decode(const smoke::v1::EncodedParticles& msg,
                                     DecodedParticles* out) {
  if (msg.format_version() != static_cast<uint32_t>(kParticleFormatVersion)) {
    return absl::UnimplementedError(absl::StrCat("particles.format_version: ", msg.format_version(),
                                                 " is not supported (this decoder reads ",
                                                 kParticleFormatVersion, ")"));
  }
  absl::StatusOr<Batch> batch_or = ReadBatch(msg);
  if (!batch_or.ok()) return batch_or.status();
  const Batch& b = *batch_or;
  absl::Status s = CheckAgainstKeyframe(msg, b);
  if (!s.ok()) return s;
  const size_t key_count = key_qx_.size();
  const size_t bound = PayloadBound(b.count, key_count, msg.keyframe(), b.has_ids, b.has_soot);
  s = decompressor_.Decompress(msg.payload(), bound, &raw_);
  if (!s.ok()) return absl::Status(s.code(), absl::StrCat("particles payload: ", s.message()));
  ByteReader r(raw_);
  qx_.resize(b.count);
  qy_.resize(b.count);
  qz_.resize(b.count);
  heat_.resize(b.count);
  id_.resize(b.count);
  soot_.resize(b.has_soot ? b.count : 0);
  size_t kept = 0;
  if (!msg.keyframe()) {
    s = ReadDelta(&r, msg, b, &kept);
    if (!s.ok()) return s;
  }
  const QuantisedOut dst{qx_.data() + kept, qy_.data() + kept,
                         qz_.data() + kept, heat_.data() + kept,
                         id_.data() + kept, b.has_soot ? soot_.data() + kept : nullptr};
  s = ReadAbsolute(&r, b.count - kept, b.bits, b.steps, b.heat_max, b.has_ids, b.has_soot,
                   static_cast<uint32_t>(msg.keyframe() ? 0 : key_count), dst);
  if (!s.ok()) return s;
  if (r.remaining() != 0) return PayloadLoss(absl::StrCat(r.remaining(), " trailing bytes"));
  Dequantise(msg, b, out);
  if (msg.keyframe()) KeepKeyframe(msg, b);
  return absl::OkStatus();
}

absl::StatusOr<ParticleDecoder::Batch> ParticleDecoder::ReadBatch(
    const smoke::v1::EncodedParticles& msg) const {
  Batch b;
  b.bounds.min_m = {msg.bounds().min_m().x(), msg.bounds().min_m().y(), msg.bounds().min_m().z()};
  b.bounds.max_m = {msg.bounds().max_m().x(), msg.bounds().max_m().y(), msg.bounds().max_m().z()};
  if (!BoxValid(b.bounds)) {
    return absl::DataLossError("particles.bounds: not min < max within +-1e6 m on every axis");
  }
  const int64_t bits64 = msg.position_bits();
  if (bits64 < kMinPositionBits || bits64 > kMaxPositionBits) {
    return absl::DataLossError(absl::StrCat("particles.position_bits: ", bits64, " is not in [",
                                            kMinPositionBits, ", ", kMaxPositionBits, "]"));
  }
  b.bits = static_cast<int>(bits64);
  const uint32_t bits_max = (uint32_t{1} << b.bits) - 1;
  b.steps = {msg.steps_x(), msg.steps_y(), msg.steps_z()};
  if (b.steps == Steps{0, 0, 0}) b.steps.fill(bits_max);  // unset: 2^bits - 1 per axis
  for (size_t a = 0; a < 3; ++a) {
    if (b.steps[a] < 1 || b.steps[a] > bits_max) {
      return absl::DataLossError(absl::StrCat("particles.steps: axis ", a, ": ", b.steps[a],
                                              " is not in [1, 2^", b.bits, " - 1]"));
    }
  }
  b.heat_bits = msg.heat_bits() == 0 ? 8 : msg.heat_bits();  // unset: 8
  if (b.heat_bits > 8) {
    return absl::DataLossError(
        absl::StrCat("particles.heat_bits: ", msg.heat_bits(), " is not in [1, 8] or 0"));
  }
  b.heat_max = (uint32_t{1} << b.heat_bits) - 1;
  if (!std::isfinite(msg.max_position_error_m()) || msg.max_position_error_m() < 0.0) {
    return absl::DataLossError("particles.max_position_error_m: not finite and >= 0");
  }
  if (!std::isfinite(msg.weight()) || msg.weight() < 0.0) {
    return absl::DataLossError("particles.weight: not finite and >= 0");
  }
  b.count = msg.count();
  if (static_cast<int64_t>(b.count) > limits_.max_particles) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "particles.count: ", b.count, " exceeds this decoder's limit of ", limits_.max_particles));
  }
  b.has_ids = msg.has_ids();
  b.has_soot = msg.has_soot();
  if (!(msg.kick_amplitude_m() >= 0.0 && msg.kick_amplitude_m() <= kMaxKickAmplitudeM)) {
    return absl::DataLossError(absl::StrCat("particles.kick_amplitude_m: ", msg.kick_amplitude_m(),
                                            " is not in [0, ", kMaxKickAmplitudeM, "]"));
  }
  return b;
}

absl::Status ParticleDecoder::CheckAgainstKeyframe(const smoke::v1::EncodedParticles& msg,
                                                   const Batch& b) const {
  if (msg.keyframe()) return absl::OkStatus();
  if (!has_keyframe_ || keyframe_tick_ != msg.keyframe_tick()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "particles: the delta needs the keyframe of tick ", msg.keyframe_tick(), "; this decoder ",
        has_keyframe_ ? absl::StrCat("holds the keyframe of tick ", keyframe_tick_)
                      : std::string("holds no keyframe")));
  }
  if (!(b.bounds == keyframe_bounds_) || b.bits != keyframe_bits_ || b.steps != keyframe_steps_ ||
      b.heat_max != keyframe_heat_max_ || b.has_ids != keyframe_ids_ ||
      b.has_soot != keyframe_soot_) {
    return absl::DataLossError(absl::StrCat(
        "particles: the delta's bounds, bits, steps, heat bits, ids or soot differ from its "
        "keyframe (tick ",
        keyframe_tick_, ")"));
  }
  if (msg.keyframe_count() != key_qx_.size()) {
    return absl::DataLossError(absl::StrCat("particles.keyframe_count: ", msg.keyframe_count(),
                                            ", the keyframe of tick ", keyframe_tick_, " has ",
                                            key_qx_.size()));
  }
  return absl::OkStatus();
}

absl::Status ParticleDecoder::ReadDelta(ByteReader* r, const smoke::v1::EncodedParticles& msg,
                                        const Batch& b, size_t* kept) {
  DeltaParts parts;
  absl::Status s = ReadKeptMask(r, key_qx_.size(), b.count, &parts.mask, kept);
  if (!s.ok()) return s;
  s = ReadResidualModes(r, &parts.mode, &parts.width);
  if (!s.ok()) return s;
  s = ReadJointBytes(r, *kept, &parts.joint, &parts.escaped);
  if (!s.ok()) return s;
  for (size_t a = 0; a < 3; ++a) {
    if (!r->ReadSpan(parts.escaped * parts.width[a], &parts.planes[a])) {
      return PayloadLoss("truncated in the residuals");
    }
  }
  heat_codes_.resize(*kept);
  if (!ReadPairs(r, *kept, heat_codes_.data())) {
    return PayloadLoss("truncated or bad in the heat changes");
  }
  for (uint8_t& c : heat_codes_) c = UnZigZagByte(c);
  if (b.has_soot && !r->ReadSpan(*kept * 4, &parts.soot)) {
    return PayloadLoss("truncated in the soot changes");
  }
  kept_.clear();
  for (size_t k = 0; k < key_qx_.size(); ++k) {
    if (parts.mask[k / 8] >> (k % 8) & 1) kept_.push_back(static_cast<uint32_t>(k));
  }
  s = PredictKicks(msg, b);
  if (!s.ok()) return s;
  return ApplyDelta(parts, b);
}

absl::Status ParticleDecoder::PredictKicks(const smoke::v1::EncodedParticles& msg, const Batch& b) {
  // The kick's prediction, when the delta used it (it needs the ids to draw each kick).
  if (!(msg.kick_amplitude_m() > 0.0 && b.has_ids)) {
    kick_.assign(3 * kept_.size(), 0);
    return absl::OkStatus();
  }
  const size_t key_count = key_qx_.size();
  if (!KickUsable(msg.kick_amplitude_m(), keyframe_moves_, msg.moves(), key_count)) {
    return absl::DataLossError(absl::StrCat(
        "particles.moves: ", msg.moves(), " from the keyframe's ", keyframe_moves_, " for ",
        key_count, " particles is not a kick this decoder draws (before the keyframe, or over ",
        kMaxKickDraws, " draws)"));
  }
  KickOffsets(msg.kick_seed(), msg.kick_amplitude_m(), keyframe_moves_, msg.moves(), key_id_, kept_,
              b.bounds, b.steps, &kick_sums_, &kick_);
  return absl::OkStatus();
}

absl::Status ParticleDecoder::ApplyDelta(const DeltaParts& parts, const Batch& b) {
  const std::array<uint32_t*, 3> q = {qx_.data(), qy_.data(), qz_.data()};
  const std::array<const uint32_t*, 3> kq = {key_qx_.data(), key_qy_.data(), key_qz_.data()};
  const size_t kept = kept_.size();
  const uint8_t* joint = parts.joint.data();
  size_t escaped = 0;
  std::array<int64_t, 3> prev{};
  for (size_t at = 0; at < kept; ++at) {
    const size_t k = kept_[at];
    uint64_t code[3];  // (not zero-filled: both branches set all three)
    if (joint[at] != kJointEscape) {
      const uint32_t byte = joint[at];
      code[0] = byte % kJointBase;
      code[1] = byte / kJointBase % kJointBase;
      code[2] = byte / (kJointBase * kJointBase);
    } else {
      for (size_t a = 0; a < 3; ++a) {
        code[a] = ReadPlaneValue(parts.planes[a].data(), parts.escaped, parts.width[a], escaped);
      }
      ++escaped;
    }
    for (size_t a = 0; a < 3; ++a) {
      int64_t res = ZigZagDecode(code[a]);
      if (parts.mode[a] == kResidualNeighbour) res += prev[a];
      prev[a] = res;
      const int64_t v = int64_t{kq[a][k]} + kick_[3 * at + a] + res;
      if (v < 0 || v > int64_t{b.steps[a]}) {
        return PayloadLoss(
            absl::StrCat("keyframe particle ", k, ": position outside ", b.bits, " bits"));
      }
      q[a][at] = static_cast<uint32_t>(v);
    }
    heat_[at] = static_cast<uint8_t>(key_heat_[k] + heat_codes_[at]);
    if (heat_[at] > b.heat_max) {
      return PayloadLoss(absl::StrCat("keyframe particle ", k, ": heat ", int{heat_[at]},
                                      " exceeds ", b.heat_max));
    }
    id_[at] = b.has_ids ? key_id_[k] : static_cast<uint32_t>(k);
    if (b.has_soot) {
      soot_[at] =
          key_soot_[k] ^ static_cast<uint32_t>(ReadPlaneValue(parts.soot.data(), kept, 4, at));
    }
  }
  return absl::OkStatus();
}

void ParticleDecoder::Dequantise(const smoke::v1::EncodedParticles& msg, const Batch& b,
                                 DecodedParticles* out) const {
  const size_t count = b.count;
  const std::array<double, 3> step = {StepOf(b.bounds, 0, b.steps[0]),
                                      StepOf(b.bounds, 1, b.steps[1]),
                                      StepOf(b.bounds, 2, b.steps[2])};
  const float heat_scale = 1.0f / static_cast<float>(b.heat_max);
  out->x.resize(count);
  out->y.resize(count);
  out->z.resize(count);
  out->heat.resize(count);
  out->id.assign(id_.begin(), id_.end());
  out->soot_kg.resize(b.has_soot ? count : 0);
  for (size_t i = 0; i < count; ++i) {
    out->x[i] = static_cast<float>(b.bounds.min_m[0] + static_cast<double>(qx_[i]) * step[0]);
    out->y[i] = static_cast<float>(b.bounds.min_m[1] + static_cast<double>(qy_[i]) * step[1]);
    out->z[i] = static_cast<float>(b.bounds.min_m[2] + static_cast<double>(qz_[i]) * step[2]);
    out->heat[i] = std::min(1.0f, static_cast<float>(heat_[i]) * heat_scale);
    if (b.has_soot) out->soot_kg[i] = std::bit_cast<float>(soot_[i]);
  }
  out->keyframe = msg.keyframe();
  out->keyframe_tick = msg.keyframe_tick();
  out->bounds = b.bounds;
  out->position_bits = b.bits;
  out->steps = b.steps;
  out->heat_bits = static_cast<int>(b.heat_bits);
  out->max_position_error_m = msg.max_position_error_m();
  out->alive = msg.alive();
  out->weight = msg.weight();
  out->has_ids = b.has_ids;
  out->has_soot = b.has_soot;
  out->moves = msg.moves();
}

void ParticleDecoder::KeepKeyframe(const smoke::v1::EncodedParticles& msg, const Batch& b) {
  has_keyframe_ = true;
  keyframe_tick_ = msg.keyframe_tick();
  keyframe_moves_ = msg.moves();
  kick_sums_.valid = false;
  keyframe_bounds_ = b.bounds;
  keyframe_bits_ = b.bits;
  keyframe_steps_ = b.steps;
  keyframe_heat_max_ = b.heat_max;
  keyframe_ids_ = b.has_ids;
  keyframe_soot_ = b.has_soot;
  key_qx_.swap(qx_);
  key_qy_.swap(qy_);
  key_qz_.swap(qz_);
  key_heat_.swap(heat_);
  key_id_.swap(id_);
  key_soot_.swap(soot_);
}

}  // namespace smoke::codec
