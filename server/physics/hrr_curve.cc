#include "server/physics/hrr_curve.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace smoke::physics {
namespace {

absl::Status CheckNonNegative(absl::string_view field, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " must be finite and >= 0, got ", value));
  }
  return absl::OkStatus();
}

absl::Status CheckPositive(absl::string_view field, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, " must be finite and > 0, got ", value));
  }
  return absl::OkStatus();
}

}  // namespace

double ConvectiveHrrKw(double hrr_kw, double convective_fraction) {
  return convective_fraction * hrr_kw;
}

double MassBurningRateKgPerS(double hrr_kw, double heat_of_combustion_kj_per_kg) {
  return hrr_kw / heat_of_combustion_kj_per_kg;
}

double SootMassRateKgPerS(double hrr_kw, double soot_yield_kg_per_kg,
                          double heat_of_combustion_kj_per_kg) {
  return soot_yield_kg_per_kg * MassBurningRateKgPerS(hrr_kw, heat_of_combustion_kj_per_kg);
}

double TSquaredAlphaKwPerS2(TSquaredClass growth) {
  switch (growth) {
    case TSquaredClass::kSlow:
      return 0.00293;
    case TSquaredClass::kMedium:
      return 0.01172;
    case TSquaredClass::kFast:
      return 0.0469;
    case TSquaredClass::kUltraFast:
      return 0.1876;
  }
  return std::numeric_limits<double>::quiet_NaN();  // not a TSquaredClass value
}

absl::StatusOr<HrrCurve> HrrCurve::Steady(double hrr_kw, double ramp_s) {
  if (absl::Status s = CheckNonNegative("hrr_kw", hrr_kw); !s.ok()) return s;
  if (absl::Status s = CheckNonNegative("ramp_s", ramp_s); !s.ok()) return s;
  return HrrCurve(Shape::kSteady, hrr_kw, ramp_s, {});
}

absl::StatusOr<HrrCurve> HrrCurve::TSquared(double alpha_kw_per_s2, double peak_kw) {
  if (absl::Status s = CheckPositive("alpha_kw_per_s2", alpha_kw_per_s2); !s.ok()) return s;
  if (absl::Status s = CheckNonNegative("peak_kw", peak_kw); !s.ok()) return s;
  return HrrCurve(Shape::kTSquared, alpha_kw_per_s2, peak_kw, {});
}

absl::StatusOr<HrrCurve> HrrCurve::TSquared(TSquaredClass growth, double peak_kw) {
  return TSquared(TSquaredAlphaKwPerS2(growth), peak_kw);
}

absl::StatusOr<HrrCurve> HrrCurve::LinearRamp(double rate_kw_per_s, double peak_kw) {
  if (absl::Status s = CheckPositive("rate_kw_per_s", rate_kw_per_s); !s.ok()) return s;
  if (absl::Status s = CheckNonNegative("peak_kw", peak_kw); !s.ok()) return s;
  return HrrCurve(Shape::kLinearRamp, rate_kw_per_s, peak_kw, {});
}

absl::StatusOr<HrrCurve> HrrCurve::Table(std::vector<HrrPoint> points) {
  if (points.empty()) return absl::InvalidArgumentError("points must not be empty");
  for (size_t i = 0; i < points.size(); ++i) {
    const std::string field = absl::StrCat("points[", i, "]");
    if (absl::Status s = CheckNonNegative(absl::StrCat(field, ".t_s"), points[i].t_s); !s.ok()) {
      return s;
    }
    if (i > 0 && points[i].t_s <= points[i - 1].t_s) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".t_s must be > points[", i - 1, "].t_s (", points[i - 1].t_s,
                       "), got ", points[i].t_s));
    }
    if (absl::Status s = CheckNonNegative(absl::StrCat(field, ".hrr_kw"), points[i].hrr_kw);
        !s.ok()) {
      return s;
    }
  }
  return HrrCurve(Shape::kTable, 0.0, 0.0, std::move(points));
}

absl::StatusOr<HrrCurve> HrrCurve::Extinguish(double t_s, double decay_s) const {
  if (extinguished()) {
    return absl::FailedPreconditionError("the fire is already extinguished; Reignite it first");
  }
  if (absl::Status s = CheckNonNegative("extinguish_s", t_s); !s.ok()) return s;
  if (absl::Status s = CheckNonNegative("decay_s", decay_s); !s.ok()) return s;
  if (!events_.empty() && t_s < events_.back().t_s) {
    return absl::InvalidArgumentError(absl::StrCat(
        "extinguish_s must not be before the re-ignition at ", events_.back().t_s, " s, got ",
        t_s));
  }
  HrrCurve out = *this;
  out.events_.push_back({Event::kOut, t_s, decay_s});
  return out;
}

absl::StatusOr<HrrCurve> HrrCurve::Reignite(double t_s) const {
  if (!extinguished()) {
    return absl::FailedPreconditionError("the fire is burning; Extinguish it first");
  }
  if (!std::isfinite(t_s) || t_s < events_.back().t_s) {
    return absl::InvalidArgumentError(absl::StrCat(
        "reignite_s must be finite and not before the extinguishment at ", events_.back().t_s,
        " s, got ", t_s));
  }
  HrrCurve out = *this;
  out.events_.push_back({Event::kReignite, t_s, 0.0});
  return out;
}

double HrrCurve::ShapeKw(double t_s) const {
  if (t_s < 0.0) return 0.0;
  switch (shape_) {
    case Shape::kSteady:
      return (b_ > 0.0 && t_s < b_) ? a_ * t_s / b_ : a_;
    case Shape::kTSquared:
      return std::min(a_ * t_s * t_s, b_);
    case Shape::kLinearRamp:
      return std::min(a_ * t_s, b_);
    case Shape::kTable: {
      if (t_s <= table_.front().t_s) return table_.front().hrr_kw;
      if (t_s >= table_.back().t_s) return table_.back().hrr_kw;
      auto hi = std::upper_bound(table_.begin(), table_.end(), t_s,
                                 [](double t, const HrrPoint& p) { return t < p.t_s; });
      auto lo = hi - 1;
      const double f = (t_s - lo->t_s) / (hi->t_s - lo->t_s);
      return lo->hrr_kw + f * (hi->hrr_kw - lo->hrr_kw);
    }
  }
  return 0.0;
}

double HrrCurve::HrrKw(double t_s) const {
  if (std::isnan(t_s)) return t_s;
  if (t_s < 0.0) return 0.0;

  // Replay the events up to t_s. The state is the origin of the current growth and the last
  // extinguishment's decay line (value at its start, start, duration).
  double origin_s = 0.0;
  bool burning = true;
  bool has_decay = false;
  double decay_from_kw = 0.0, decay_start_s = 0.0, decay_s = 0.0;
  auto decay_kw = [&](double t) {
    if (!has_decay || decay_s <= 0.0) return 0.0;
    const double left = 1.0 - (t - decay_start_s) / decay_s;
    return left > 0.0 ? decay_from_kw * left : 0.0;
  };
  auto value_kw = [&](double t) {
    const double decaying = decay_kw(t);
    return burning ? std::max(ShapeKw(t - origin_s), decaying) : decaying;
  };
  for (const Event& event : events_) {
    if (event.t_s > t_s) break;
    if (event.kind == Event::kOut) {
      decay_from_kw = value_kw(event.t_s);
      decay_start_s = event.t_s;
      decay_s = event.decay_s;
      has_decay = true;
      burning = false;
    } else {
      origin_s = event.t_s;
      burning = true;
    }
  }
  return value_kw(t_s);
}

}  // namespace smoke::physics
