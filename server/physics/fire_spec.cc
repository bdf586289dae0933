#include "server/physics/fire_spec.h"

#include <cmath>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"

namespace smoke::physics {
namespace {

// Prefixes a factory's error message with the path of the message it read.
absl::Status Prefixed(absl::string_view prefix, const absl::Status& status) {
  return absl::Status(status.code(), absl::StrCat(prefix, status.message()));
}

absl::Status CheckRange(absl::string_view field, double value, double lo, double hi,
                        bool lo_open) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (ok) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(field, ": must be in ", lo_open ? "(" : "[",
                                                 lo, ", ", hi, "], got ", value));
}

absl::StatusOr<TSquaredClass> GrowthClass(smoke::v1::FireGrowth growth) {
  switch (growth) {
    case smoke::v1::FIRE_GROWTH_SLOW:
      return TSquaredClass::kSlow;
    case smoke::v1::FIRE_GROWTH_MEDIUM:
      return TSquaredClass::kMedium;
    case smoke::v1::FIRE_GROWTH_FAST:
      return TSquaredClass::kFast;
    case smoke::v1::FIRE_GROWTH_ULTRA_FAST:
      return TSquaredClass::kUltraFast;
    default:
      return absl::InvalidArgumentError(absl::StrCat("growth: unknown value ", growth));
  }
}

// The HRR values of a proto curve must not exceed kMaxHrrKw (the curve factories check the
// rest: finite, >= 0).
absl::Status CheckBelowLimit(absl::string_view field, double hrr_kw) {
  if (!(hrr_kw > kMaxHrrKw)) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(field, ": must be at most ", kMaxHrrKw, " kW, got ", hrr_kw));
}


absl::Status CheckCurveLimit(const smoke::v1::HrrCurve& proto) {
  switch (proto.shape_case()) {
    case smoke::v1::HrrCurve::kSteady:
      return CheckBelowLimit("steady.hrr_kw", proto.steady().hrr_kw());
    case smoke::v1::HrrCurve::kTSquared:
      return CheckBelowLimit("t_squared.peak_kw", proto.t_squared().peak_kw());
    case smoke::v1::HrrCurve::kLinearRamp:
      return CheckBelowLimit("linear_ramp.peak_kw", proto.linear_ramp().peak_kw());
    case smoke::v1::HrrCurve::kTable:
      for (int i = 0; i < proto.table().points_size(); ++i) {
        if (absl::Status s = CheckBelowLimit(absl::StrCat("table.points[", i, "].hrr_kw"),
                                        proto.table().points(i).hrr_kw());
            !s.ok()) {
          return s;
        }
      }
      return absl::OkStatus();
    case smoke::v1::HrrCurve::SHAPE_NOT_SET:
      break;
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status CheckHrrKw(absl::string_view field, double hrr_kw) {
  if (std::isfinite(hrr_kw) && hrr_kw >= 0.0 && hrr_kw <= kMaxHrrKw) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(field, ": must be in [0, ", kMaxHrrKw, "] kW, got ", hrr_kw));
}

absl::StatusOr<HrrCurve> HrrCurveFromProto(const smoke::v1::HrrCurve& proto) {
  if (absl::Status s = CheckCurveLimit(proto); !s.ok()) return s;
  switch (proto.shape_case()) {
    case smoke::v1::HrrCurve::kSteady: {
      absl::StatusOr<HrrCurve> c = HrrCurve::Steady(proto.steady().hrr_kw(), proto.steady().ramp_s());
      if (!c.ok()) return Prefixed("steady.", c.status());
      return c;
    }
    case smoke::v1::HrrCurve::kTSquared: {
      const smoke::v1::TSquaredHrr& t2 = proto.t_squared();
      absl::StatusOr<HrrCurve> c;
      if (t2.growth() != smoke::v1::FIRE_GROWTH_UNSPECIFIED) {
        if (t2.alpha_kw_per_s2() != 0.0) {
          return absl::InvalidArgumentError(
              "t_squared: give growth or alpha_kw_per_s2, not both");
        }
        absl::StatusOr<TSquaredClass> growth = GrowthClass(t2.growth());
        if (!growth.ok()) return Prefixed("t_squared.", growth.status());
        c = HrrCurve::TSquared(*growth, t2.peak_kw());
      } else {
        c = HrrCurve::TSquared(t2.alpha_kw_per_s2(), t2.peak_kw());
      }
      if (!c.ok()) return Prefixed("t_squared.", c.status());
      return c;
    }
    case smoke::v1::HrrCurve::kLinearRamp: {
      absl::StatusOr<HrrCurve> c =
          HrrCurve::LinearRamp(proto.linear_ramp().rate_kw_per_s(), proto.linear_ramp().peak_kw());
      if (!c.ok()) return Prefixed("linear_ramp.", c.status());
      return c;
    }
    case smoke::v1::HrrCurve::kTable: {
      std::vector<HrrPoint> points;
      points.reserve(static_cast<size_t>(proto.table().points_size()));
      for (const smoke::v1::HrrPoint& p : proto.table().points()) {
        points.push_back({p.t_s(), p.hrr_kw()});
      }
      absl::StatusOr<HrrCurve> c = HrrCurve::Table(std::move(points));
      if (!c.ok()) return Prefixed("table.", c.status());
      return c;
    }
    case smoke::v1::HrrCurve::SHAPE_NOT_SET:
      break;
  }
  return absl::InvalidArgumentError(
      "shape: no curve set (steady, t_squared, linear_ramp or table)");
}

absl::StatusOr<std::optional<FireSpec>> FireSpecFromProto(const smoke::v1::Fire& fire) {
  const bool has_fuel = fire.has_convective_fraction() || fire.has_soot_yield_kg_per_kg() ||
                        fire.has_heat_of_combustion_kj_per_kg() || fire.has_extinguish_decay_s();
  if (!fire.has_hrr()) {
    if (has_fuel) {
      return absl::InvalidArgumentError(
          "hrr: required when convective_fraction, soot_yield_kg_per_kg, "
          "heat_of_combustion_kj_per_kg or extinguish_decay_s is set");
    }
    return std::optional<FireSpec>();
  }
  if (fire.emission_particles_per_s() != 0.0) {
    return absl::InvalidArgumentError(
        "emission_particles_per_s: must be 0 for a fire with an hrr (its emission follows "
        "from the plume)");
  }
  absl::StatusOr<HrrCurve> curve = HrrCurveFromProto(fire.hrr());
  if (!curve.ok()) return Prefixed("hrr.", curve.status());
  FireSpec spec{*std::move(curve), Fuel{}, 0.0};
  if (fire.has_convective_fraction()) {
    if (absl::Status s = CheckRange("convective_fraction", fire.convective_fraction(), 0.0, 1.0,
                                    /*lo_open=*/true);
        !s.ok()) {
      return s;
    }
    spec.fuel.convective_fraction = fire.convective_fraction();
  }
  if (fire.has_soot_yield_kg_per_kg()) {
    if (absl::Status s = CheckRange("soot_yield_kg_per_kg", fire.soot_yield_kg_per_kg(), 0.0, 1.0,
                                    /*lo_open=*/false);
        !s.ok()) {
      return s;
    }
    spec.fuel.soot_yield_kg_per_kg = fire.soot_yield_kg_per_kg();
  }
  if (fire.has_heat_of_combustion_kj_per_kg()) {
    if (absl::Status s = CheckRange("heat_of_combustion_kj_per_kg",
                                    fire.heat_of_combustion_kj_per_kg(), 1000.0, 100000.0,
                                    /*lo_open=*/false);
        !s.ok()) {
      return s;
    }
    spec.fuel.heat_of_combustion_kj_per_kg = fire.heat_of_combustion_kj_per_kg();
  }
  if (fire.has_extinguish_decay_s()) {
    if (absl::Status s = CheckRange("extinguish_decay_s", fire.extinguish_decay_s(), 0.0, 86400.0,
                                    /*lo_open=*/false);
        !s.ok()) {
      return s;
    }
    spec.extinguish_decay_s = fire.extinguish_decay_s();
  }
  return std::optional<FireSpec>(std::move(spec));
}

}  // namespace smoke::physics
