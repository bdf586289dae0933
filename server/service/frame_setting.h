// FrameSetting: what one subscription asks a room to stream, after validation. Subscriptions
// with equal settings share one encoder and the same frame bytes (FrameHub); Key() is the
// identity used for that sharing. Snapped() puts a setting on the server's fixed lattice of
// rates, regions and budgets first, so that nearby requests share (docs/codec.md, "Bandwidth
// budget").
#ifndef SMOKE_SERVER_SERVICE_FRAME_SETTING_H_
#define SMOKE_SERVER_SERVICE_FRAME_SETTING_H_

#include <cstdint>
#include <optional>
#include <string>

#include "codec/axis_box.h"

namespace smoke::service {

inline constexpr double kDefaultRateHz = 10.0;
inline constexpr double kMinRateHz = 0.01;  // a frame every 100 simulated seconds
inline constexpr double kMaxRateHz = 100.0;
inline constexpr uint32_t kDefaultParticleBudget = 10000;
inline constexpr int kDefaultPositionBits = 10;
inline constexpr int kDefaultHeatBits = 8;
inline constexpr double kMinPositionErrorM = 0.0005;
inline constexpr double kMaxPositionErrorM = 1.0;

struct FrameSetting {
  bool grid = false;
  bool particles = false;
  bool metrics = false;
  bool soot = false;  // the soot density field (Frame.soot_kg_m3)
  bool temperature = false;  // the temperature field (Frame.temperature_c)
  uint64_t period_ticks = 1;  // a frame on every step whose index is a multiple of this
  int lod = 0;
  std::optional<codec::AxisBox> roi_m;  // grid region of interest
  uint32_t particle_budget = kDefaultParticleBudget;
  int position_bits = kDefaultPositionBits;
  double max_position_error_m = 0.0;  // > 0: overrides position_bits
  int heat_bits = kDefaultHeatBits;
  // The bandwidth budget, kbit/s, one of codec::kBudgetClassesKbitS once snapped.
  uint32_t max_kbit_per_s = 1000;
  // Who asked (the token's name), for the per-token caps; not part of Key().
  std::string owner;

  // Equal for settings that produce the same frames; fields a channel does not use are left
  // out (a metrics-only subscriber shares with every other metrics-only one, whatever its lod).
  std::string Key() const;
  // The setting streams something besides metrics, so it has a bandwidth to fit.
  bool HasParts() const { return grid || particles || soot || temperature; }
};

// Edge of the lattice a region of interest snaps out to, metres.
inline constexpr double kRoiSnapM = 0.5;

// `setting` on the server's lattice: the frame period to the nearest of 1, 2, 3, 4, 5, 6, 8
// times a power of ten steps; the region of interest outward to multiples of kRoiSnapM; the
// particle budget and the position error bound down to the largest 1, 2, 3, 4, 5, 6 or 8 x 10^k
// at or below them (so the request's "at most" still holds); the bandwidth budget down to its
// class (codec::BudgetClassKbitS). Idempotent.
FrameSetting Snapped(const FrameSetting& setting);

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_FRAME_SETTING_H_
