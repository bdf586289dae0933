#include "server/service/frame_setting.h"

#include <array>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "codec/stream_level.h"

namespace smoke::service {
namespace {

// The nearest (in ratio) of 1, 2, 3, 4, 5, 6, 8 x 10^k to `period`.
uint64_t SnappedPeriod(uint64_t period) {
  static constexpr std::array<uint64_t, 8> kMantissas = {1, 2, 3, 4, 5, 6, 8, 10};
  if (period <= 1) return 1;
  uint64_t decade = 1;
  while (period >= 10 * decade && decade <= UINT64_MAX / 100) decade *= 10;
  uint64_t best = decade;
  for (uint64_t m : kMantissas) {
    const uint64_t candidate = m * decade;
    if (std::abs(std::log(static_cast<double>(candidate) / static_cast<double>(period))) <
        std::abs(std::log(static_cast<double>(best) / static_cast<double>(period)))) {
      best = candidate;
    }
  }
  return best;
}

// The largest of 1, 2, 3, 4, 5, 6, 8 x 10^k (k any integer) that is <= `v` (> 0).
double SnappedDown(double v) {
  static constexpr std::array<double, 7> kMantissas = {1, 2, 3, 4, 5, 6, 8};
  const double decade = std::pow(10.0, std::floor(std::log10(v)));
  double best = decade;
  for (double m : kMantissas) {
    // The tolerance keeps values already on the lattice there despite the rounding of pow.
    if (m * decade <= v * (1.0 + 1e-12)) best = m * decade;
  }
  return best;
}

}  // namespace

FrameSetting Snapped(const FrameSetting& setting) {
  FrameSetting out = setting;
  out.period_ticks = SnappedPeriod(setting.period_ticks);
  if (out.roi_m.has_value()) {
    for (int a = 0; a < 3; ++a) {
      out.roi_m->min_m[a] = std::floor(out.roi_m->min_m[a] / kRoiSnapM) * kRoiSnapM;
      out.roi_m->max_m[a] = std::ceil(out.roi_m->max_m[a] / kRoiSnapM) * kRoiSnapM;
    }
  }
  if (out.particle_budget > 0) {
    out.particle_budget = static_cast<uint32_t>(
        std::lround(SnappedDown(static_cast<double>(out.particle_budget))));
  }
  if (out.max_position_error_m > 0.0) {
    out.max_position_error_m = SnappedDown(out.max_position_error_m);
  }
  out.max_kbit_per_s = codec::BudgetClassKbitS(setting.max_kbit_per_s);
  return out;
}

std::string FrameSetting::Key() const {
  std::string key = absl::StrCat("p", period_ticks, grid ? ",g" : "", particles ? ",pt" : "",
                                 metrics ? ",m" : "", soot ? ",soot" : "",
                                 temperature ? ",temp" : "");
  if (HasParts()) absl::StrAppend(&key, ",kbit", max_kbit_per_s);
  if (grid || soot || temperature) absl::StrAppend(&key, ",lod", lod);
  if (grid) {
    if (roi_m.has_value()) {
      absl::StrAppend(&key, ",roi", roi_m->min_m[0], ":", roi_m->min_m[1], ":", roi_m->min_m[2],
                      ":", roi_m->max_m[0], ":", roi_m->max_m[1], ":", roi_m->max_m[2]);
    }
  }
  if (particles) {
    absl::StrAppend(&key, ",b", particle_budget, ",heat", heat_bits);
    if (max_position_error_m > 0.0) {
      absl::StrAppend(&key, ",err", max_position_error_m);  // shortest round-trip digits
    } else {
      absl::StrAppend(&key, ",bits", position_bits);
    }
  }
  return key;
}

}  // namespace smoke::service
