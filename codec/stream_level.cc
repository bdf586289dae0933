#include "codec/stream_level.h"

#include <algorithm>
#include <cmath>

namespace smoke::codec {
namespace {

// Measured on the example rooms (bench_codec, K = 10, docs/codec.md): bits per coded cell and
// frame of a 1/255 grid at lod 0, 1, 2 (coarser cells hold more particles, so more bits each).
constexpr std::array<double, 3> kGridBitsPerCodedCell = {3.0, 5.0, 8.0};
// Bits per sent particle and frame on the 1 cm lattice with 5-bit heat and ids, keyframes
// included; each halving of the lattice step costs about a bit per axis more, each heat bit
// above 5 about 0.4.
constexpr double kParticleBitsAt1Cm = 13.0;
constexpr double kBitsPerLatticeHalving = 3.0;
constexpr double kBitsPerHeatBit = 0.4;
// Particles in every n-th frame: each delta is n times as far from its keyframe, about half a
// bit per axis more per doubling.
constexpr double kBitsPerRateHalving = 1.5;
constexpr double kFrameOverheadBits = 800.0;  // header, metrics
// A 16-bit field (soot, temperature), per coded cell and frame (bench_codec: both fields 43.9 kB
// per frame over 24,576 cells at lod 0, 6.3 kB over 3,072 at lod 1).
constexpr std::array<double, 3> kFieldBitsPerCodedCell = {7.0, 8.0, 9.0};

// The position error per axis `options` give over `bounds` (the widest axis).
double PositionErrorM(const ParticleEncoderOptions& options, const AxisBox& bounds) {
  if (options.max_position_error_m > 0.0) return options.max_position_error_m;
  double extent = 0.0;
  for (int a = 0; a < 3; ++a) extent = std::max(extent, bounds.max_m[a] - bounds.min_m[a]);
  return extent / (2.0 * (std::ldexp(1.0, options.position_bits) - 1.0));
}

int64_t CodedCells(int n, int lod) { return (n + (1 << lod) - 1) >> lod; }

}  // namespace

uint32_t BudgetClassKbitS(uint32_t requested_kbit_s) {
  const uint32_t budget = requested_kbit_s == 0 ? kDefaultBudgetKbitS : requested_kbit_s;
  uint32_t snapped = kBudgetClassesKbitS.front();
  for (uint32_t c : kBudgetClassesKbitS) {
    if (c <= budget) snapped = c;
  }
  return snapped;
}

FrameEncoderOptions ApplyLevel(const FrameEncoderOptions& requested, int level,
                               const AxisBox& bounds) {
  const StreamLevel& l = kStreamLevels[static_cast<size_t>(std::clamp(level, 0, kTopLevel))];
  FrameEncoderOptions out = requested;
  out.grid.lod = std::max(requested.grid.lod, l.lod);
  if (l.particle_budget > 0) {
    const size_t cap = l.particle_budget;
    out.particles.budget = requested.particles.budget == 0
                               ? cap
                               : std::min(requested.particles.budget, cap);
  }
  out.particle_every = std::max(requested.particle_every, l.particle_every);
  out.particles.heat_bits = std::min(requested.particles.heat_bits, l.heat_bits);
  if (l.max_position_error_m > 0.0 &&
      PositionErrorM(requested.particles, bounds) < l.max_position_error_m) {
    out.particles.max_position_error_m = l.max_position_error_m;
  }
  return out;
}

double EstimateKbitS(const FrameEncoderOptions& options, const EstimateInputs& inputs) {
  double bits = kFrameOverheadBits;
  const int lod = std::clamp(options.grid.lod, 0, 2);
  const double cells = static_cast<double>(CodedCells(inputs.nx, lod) * CodedCells(inputs.ny, lod) *
                                           CodedCells(inputs.nz, lod));
  if (inputs.grid) bits += cells * kGridBitsPerCodedCell[static_cast<size_t>(lod)];
  bits += inputs.fields * cells * kFieldBitsPerCodedCell[static_cast<size_t>(lod)];
  if (inputs.particles) {
    const size_t budget = options.particles.budget == 0 ? inputs.alive : options.particles.budget;
    const double sent = static_cast<double>(std::min(budget, inputs.alive));
    const double error_m = std::max(PositionErrorM(options.particles, inputs.bounds), 1e-6);
    const double per_particle =
        std::max(4.0, kParticleBitsAt1Cm + kBitsPerLatticeHalving * std::log2(0.01 / error_m) +
                          kBitsPerHeatBit * (options.particles.heat_bits - 5) +
                          kBitsPerRateHalving * std::log2(std::max(1, options.particle_every)));
    bits += sent * per_particle / std::max(1, options.particle_every);
  }
  return bits * inputs.rate_hz / 1000.0;
}

void StreamLevelController::Start(const FrameEncoderOptions& requested,
                                  const EstimateInputs& inputs) {
  level_ = 0;
  for (int l = 0; l <= kTopLevel; ++l) {
    estimate_kbit_s_[static_cast<size_t>(l)] =
        EstimateKbitS(ApplyLevel(requested, l, inputs.bounds), inputs);
    if (estimate_kbit_s_[static_cast<size_t>(l)] <= 0.9 * budget_kbit_s_) level_ = l;
  }
  over_budget_at_window_.fill(-1);
  windows_ = 0;
  window_frames_ = 0;
  window_bytes_ = 0.0;
  window_s_ = 0.0;
}

bool StreamLevelController::Observe(size_t bytes, double dt_s) {
  if (!(dt_s > 0.0)) return false;
  window_bytes_ += static_cast<double>(bytes);
  window_s_ += dt_s;
  if (++window_frames_ < kWindowFrames) return false;
  return EndWindow();
}

bool StreamLevelController::EndWindow() {
  measured_kbit_s_ = 8.0 * window_bytes_ / window_s_ / 1000.0;
  ++windows_;
  window_frames_ = 0;
  window_bytes_ = 0.0;
  window_s_ = 0.0;
  const double budget = static_cast<double>(budget_kbit_s_);
  if (measured_kbit_s_ > budget && level_ > 0) {
    over_budget_at_window_[static_cast<size_t>(level_)] = windows_;
    --level_;
    return true;
  }
  if (level_ == kTopLevel) return false;
  const size_t up = static_cast<size_t>(level_ + 1);
  const bool held = over_budget_at_window_[up] >= 0 &&
                    windows_ - over_budget_at_window_[up] < kHoldWindows;
  const double ratio =
      estimate_kbit_s_[up] / std::max(estimate_kbit_s_[static_cast<size_t>(level_)], 1e-9);
  if (!held && measured_kbit_s_ * ratio <= 0.8 * budget) {
    ++level_;
    return true;
  }
  return false;
}

}  // namespace smoke::codec
