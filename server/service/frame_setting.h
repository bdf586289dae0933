// FrameSetting: what one subscription asks a room to stream, after validation. Subscriptions
// with equal settings share one encoder and the same frame bytes (FrameHub); Key() is the
// identity used for that sharing.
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
  uint64_t period_ticks = 1;  // a frame on every step whose index is a multiple of this
  int lod = 0;
  std::optional<codec::AxisBox> roi_m;  // grid region of interest
  uint32_t particle_budget = kDefaultParticleBudget;
  int position_bits = kDefaultPositionBits;
  double max_position_error_m = 0.0;  // > 0: overrides position_bits
  int heat_bits = kDefaultHeatBits;

  // Equal for settings that produce the same frames; fields a channel does not use are left
  // out (a metrics-only subscriber shares with every other metrics-only one, whatever its lod).
  std::string Key() const;
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_FRAME_SETTING_H_
