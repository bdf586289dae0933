#include "server/physics/fire_spec.h"

#include <limits>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "google/protobuf/text_format.h"
#include "gtest/gtest.h"
#include "server/physics/hrr_curve.h"
#include "smoke/v1/scenario.pb.h"
#include "tests/support/status_matchers.h"

namespace smoke::physics {
namespace {

using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;

constexpr absl::StatusCode kBad = absl::StatusCode::kInvalidArgument;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

smoke::v1::Fire FireFromText(const std::string& text) {
  smoke::v1::Fire fire;
  EXPECT_TRUE(google::protobuf::TextFormat::ParseFromString(text, &fire)) << text;
  return fire;
}

// The spec of a fire that must have one.
FireSpec SpecOf(const std::string& text) {
  absl::StatusOr<std::optional<FireSpec>> spec = FireSpecFromProto(FireFromText(text));
  EXPECT_THAT(spec, IsOk());
  if (!spec.ok() || !spec->has_value()) {
    ADD_FAILURE() << "no spec for " << text;
    return FireSpec{*HrrCurve::Steady(0.0), Fuel{}, 0.0};
  }
  return **spec;
}

TEST(FireSpecTest, SteadyCurveRampsThenHolds) {
  const FireSpec spec = SpecOf(R"pb(hrr { steady { hrr_kw: 100 ramp_s: 2 } })pb");
  EXPECT_DOUBLE_EQ(spec.curve.HrrKw(0.0), 0.0);
  EXPECT_DOUBLE_EQ(spec.curve.HrrKw(1.0), 50.0);
  EXPECT_DOUBLE_EQ(spec.curve.HrrKw(2.0), 100.0);
  EXPECT_DOUBLE_EQ(spec.curve.HrrKw(500.0), 100.0);
  // No ramp: full power from t = 0.
  const FireSpec at_once = SpecOf(R"pb(hrr { steady { hrr_kw: 40 } })pb");
  EXPECT_DOUBLE_EQ(at_once.curve.HrrKw(0.0), 40.0);
  EXPECT_DOUBLE_EQ(at_once.curve.HrrKw(-1.0), 0.0);
}

TEST(FireSpecTest, TSquaredWithAnExplicitAlphaCapsAtItsPeak) {
  const FireSpec spec =
      SpecOf(R"pb(hrr { t_squared { alpha_kw_per_s2: 0.1 peak_kw: 50 } })pb");
  EXPECT_DOUBLE_EQ(spec.curve.HrrKw(10.0), 10.0);  // 0.1 * 10^2
  EXPECT_DOUBLE_EQ(spec.curve.HrrKw(100.0), 50.0);
}

TEST(FireSpecTest, TSquaredGrowthClassesAreTheirNamedAlphas) {
  const struct {
    const char* growth;
    TSquaredClass growth_class;
  } kClasses[] = {{"FIRE_GROWTH_SLOW", TSquaredClass::kSlow},
                  {"FIRE_GROWTH_MEDIUM", TSquaredClass::kMedium},
                  {"FIRE_GROWTH_FAST", TSquaredClass::kFast},
                  {"FIRE_GROWTH_ULTRA_FAST", TSquaredClass::kUltraFast}};
  for (const auto& c : kClasses) {
    SCOPED_TRACE(c.growth);
    const double alpha = TSquaredAlphaKwPerS2(c.growth_class);
    const FireSpec by_class = SpecOf(std::string("hrr { t_squared { growth: ") + c.growth +
                                     " peak_kw: 1e6 } }");
    const FireSpec by_alpha =
        SpecOf("hrr { t_squared { alpha_kw_per_s2: " + std::to_string(alpha) +
               " peak_kw: 1e6 } }");
    for (const double t : {0.0, 10.0, 75.0, 150.0, 600.0}) {
      EXPECT_DOUBLE_EQ(by_class.curve.HrrKw(t), alpha * t * t) << "t = " << t;
      EXPECT_NEAR(by_alpha.curve.HrrKw(t), by_class.curve.HrrKw(t), 1e-9 * (1.0 + alpha * t * t))
          << "t = " << t;
    }
  }
  // Fast: 0.0469 * 120^2 = 675.36 kW, and the peak holds after it is reached.
  const FireSpec fast = SpecOf(R"pb(hrr { t_squared { growth: FIRE_GROWTH_FAST peak_kw: 500 } })pb");
  EXPECT_DOUBLE_EQ(fast.curve.HrrKw(60.0), 0.0469 * 3600.0);
  EXPECT_DOUBLE_EQ(fast.curve.HrrKw(120.0), 500.0);
}

TEST(FireSpecTest, TSquaredRejectsBothGrowthAndAlphaAndNeither) {
  const smoke::v1::Fire both = FireFromText(
      R"pb(hrr { t_squared { growth: FIRE_GROWTH_FAST alpha_kw_per_s2: 0.05 peak_kw: 100 } })pb");
  EXPECT_THAT(FireSpecFromProto(both),
              StatusIs(kBad, "hrr.t_squared: give growth or alpha_kw_per_s2, not both"));
  const smoke::v1::Fire neither = FireFromText(R"pb(hrr { t_squared { peak_kw: 100 } })pb");
  EXPECT_THAT(FireSpecFromProto(neither), StatusIs(kBad, "hrr.t_squared.alpha_kw_per_s2"));
  smoke::v1::Fire unknown = FireFromText(R"pb(hrr { t_squared { peak_kw: 100 } })pb");
  unknown.mutable_hrr()->mutable_t_squared()->set_growth(static_cast<smoke::v1::FireGrowth>(9));
  EXPECT_THAT(FireSpecFromProto(unknown), StatusIs(kBad, "hrr.t_squared.growth: unknown value 9"));
}

TEST(FireSpecTest, LinearRampRisesAtItsRateToItsPeak) {
  const FireSpec spec = SpecOf(R"pb(hrr { linear_ramp { rate_kw_per_s: 10 peak_kw: 100 } })pb");
  EXPECT_DOUBLE_EQ(spec.curve.HrrKw(5.0), 50.0);
  EXPECT_DOUBLE_EQ(spec.curve.HrrKw(10.0), 100.0);
  EXPECT_DOUBLE_EQ(spec.curve.HrrKw(20.0), 100.0);
  EXPECT_THAT(FireSpecFromProto(
                  FireFromText(R"pb(hrr { linear_ramp { rate_kw_per_s: 0 peak_kw: 100 } })pb")),
              StatusIs(kBad, "hrr.linear_ramp.rate_kw_per_s"));
}

TEST(FireSpecTest, TableIsPiecewiseLinearAndHoldsItsEnds) {
  const FireSpec spec = SpecOf(R"pb(hrr {
                                      table {
                                        points { t_s: 0 hrr_kw: 0 }
                                        points { t_s: 10 hrr_kw: 100 }
                                        points { t_s: 20 hrr_kw: 50 }
                                      }
                                    })pb");
  EXPECT_DOUBLE_EQ(spec.curve.HrrKw(5.0), 50.0);
  EXPECT_DOUBLE_EQ(spec.curve.HrrKw(10.0), 100.0);
  EXPECT_DOUBLE_EQ(spec.curve.HrrKw(15.0), 75.0);
  EXPECT_DOUBLE_EQ(spec.curve.HrrKw(30.0), 50.0);
}

TEST(FireSpecTest, BadCurveValuesNameTheirField) {
  EXPECT_THAT(FireSpecFromProto(FireFromText(R"pb(hrr { steady { hrr_kw: -1 } })pb")),
              StatusIs(kBad, "hrr.steady.hrr_kw must be finite and >= 0, got -1"));
  // Past 1 GW every derived rate would lose meaning (and the emitter's counters overflow).
  EXPECT_THAT(FireSpecFromProto(FireFromText(R"pb(hrr { steady { hrr_kw: 2e6 } })pb")),
              StatusIs(kBad, "hrr.steady.hrr_kw: must be at most 1e+06 kW, got 2e+06"));
  EXPECT_THAT(
      FireSpecFromProto(FireFromText(
          R"pb(hrr { table { points { t_s: 0 hrr_kw: 0 } points { t_s: 9 hrr_kw: 1e7 } } })pb")),
      StatusIs(kBad, "hrr.table.points[1].hrr_kw: must be at most 1e+06 kW"));
  EXPECT_THAT(FireSpecFromProto(FireFromText(
                  R"pb(hrr { t_squared { growth: FIRE_GROWTH_FAST peak_kw: 1e6 } })pb")),
              IsOk());
  EXPECT_THAT(FireSpecFromProto(FireFromText(R"pb(hrr { steady { hrr_kw: 1 ramp_s: -2 } })pb")),
              StatusIs(kBad, "hrr.steady.ramp_s"));
  EXPECT_THAT(FireSpecFromProto(FireFromText(R"pb(hrr {
                                                  table {
                                                    points { t_s: 5 hrr_kw: 10 }
                                                    points { t_s: 5 hrr_kw: 20 }
                                                  }
                                                })pb")),
              StatusIs(kBad, "hrr.table.points[1].t_s must be > points[0].t_s"));
  EXPECT_THAT(FireSpecFromProto(FireFromText(R"pb(hrr { table { points { t_s: 1 hrr_kw: -3 } } })pb")),
              StatusIs(kBad, "hrr.table.points[0].hrr_kw"));
  EXPECT_THAT(FireSpecFromProto(FireFromText(R"pb(hrr { table {} })pb")),
              StatusIs(kBad, "hrr.table.points must not be empty"));
  smoke::v1::Fire nan_hrr = FireFromText(R"pb(hrr { steady { hrr_kw: 1 } })pb");
  nan_hrr.mutable_hrr()->mutable_steady()->set_hrr_kw(kNaN);
  EXPECT_THAT(FireSpecFromProto(nan_hrr), StatusIs(kBad, "hrr.steady.hrr_kw"));
}

TEST(FireSpecTest, HrrWithoutAShapeIsAnError) {
  smoke::v1::Fire fire;
  fire.mutable_hrr();  // present, but no oneof member set
  EXPECT_THAT(FireSpecFromProto(fire), StatusIs(kBad, "hrr.shape: no curve set"));
  // The curve factory alone names the field relative to the HrrCurve.
  EXPECT_THAT(HrrCurveFromProto(smoke::v1::HrrCurve()), StatusIs(kBad, "shape: no curve set"));
  smoke::v1::HrrCurve steady;
  steady.mutable_steady()->set_hrr_kw(-5);
  EXPECT_THAT(HrrCurveFromProto(steady), StatusIs(kBad, "steady.hrr_kw"));
}

TEST(FireSpecTest, DefaultsAreFilledIn) {
  const FireSpec spec = SpecOf(R"pb(hrr { steady { hrr_kw: 100 } })pb");
  EXPECT_EQ(spec.fuel.convective_fraction, kDefaultConvectiveFraction);
  EXPECT_EQ(spec.fuel.soot_yield_kg_per_kg, kDefaultSootYieldKgPerKg);
  EXPECT_EQ(spec.fuel.heat_of_combustion_kj_per_kg, kDefaultHeatOfCombustionKjPerKg);
  EXPECT_EQ(spec.extinguish_decay_s, 0.0);
  EXPECT_EQ(kDefaultConvectiveFraction, 0.7);
  EXPECT_EQ(kDefaultSootYieldKgPerKg, 0.05);
  EXPECT_EQ(kDefaultHeatOfCombustionKjPerKg, 46000.0);
}

TEST(FireSpecTest, FuelFieldsOverrideTheDefaults) {
  const FireSpec spec = SpecOf(R"pb(hrr { steady { hrr_kw: 100 } }
                                    convective_fraction: 0.6
                                    soot_yield_kg_per_kg: 0
                                    heat_of_combustion_kj_per_kg: 20000
                                    extinguish_decay_s: 30)pb");
  EXPECT_EQ(spec.fuel.convective_fraction, 0.6);
  EXPECT_EQ(spec.fuel.soot_yield_kg_per_kg, 0.0);  // an explicit 0 is not the default
  EXPECT_EQ(spec.fuel.heat_of_combustion_kj_per_kg, 20000.0);
  EXPECT_EQ(spec.extinguish_decay_s, 30.0);
  // The ranges' closed ends are accepted.
  EXPECT_THAT(FireSpecFromProto(FireFromText(R"pb(hrr { steady { hrr_kw: 1 } }
                                                  convective_fraction: 1
                                                  soot_yield_kg_per_kg: 1
                                                  heat_of_combustion_kj_per_kg: 1000
                                                  extinguish_decay_s: 0)pb")),
              IsOk());
}

TEST(FireSpecTest, OutOfRangeFuelValuesNameTheirField) {
  const std::string hrr = "hrr { steady { hrr_kw: 100 } } ";
  EXPECT_THAT(FireSpecFromProto(FireFromText(hrr + "soot_yield_kg_per_kg: 2")),
              StatusIs(kBad, "soot_yield_kg_per_kg: must be in [0, 1], got 2"));
  EXPECT_THAT(FireSpecFromProto(FireFromText(hrr + "soot_yield_kg_per_kg: -0.1")),
              StatusIs(kBad, "soot_yield_kg_per_kg"));
  EXPECT_THAT(FireSpecFromProto(FireFromText(hrr + "convective_fraction: 0")),
              StatusIs(kBad, "convective_fraction: must be in (0, 1], got 0"));
  EXPECT_THAT(FireSpecFromProto(FireFromText(hrr + "convective_fraction: 1.5")),
              StatusIs(kBad, "convective_fraction"));
  EXPECT_THAT(FireSpecFromProto(FireFromText(hrr + "heat_of_combustion_kj_per_kg: 500")),
              StatusIs(kBad, "heat_of_combustion_kj_per_kg: must be in [1000, 100000], got 500"));
  EXPECT_THAT(FireSpecFromProto(FireFromText(hrr + "extinguish_decay_s: -1")),
              StatusIs(kBad, "extinguish_decay_s: must be in [0, 86400], got -1"));
  smoke::v1::Fire nan_yield = FireFromText(hrr);
  nan_yield.set_soot_yield_kg_per_kg(kNaN);
  EXPECT_THAT(FireSpecFromProto(nan_yield), StatusIs(kBad, "soot_yield_kg_per_kg"));
}

TEST(FireSpecTest, HrrTogetherWithAnEmissionRateIsAnError) {
  EXPECT_THAT(
      FireSpecFromProto(FireFromText(
          R"pb(hrr { steady { hrr_kw: 100 } } emission_particles_per_s: 500)pb")),
      StatusIs(kBad, "emission_particles_per_s: must be 0 for a fire with an hrr"));
}

TEST(FireSpecTest, BareSourceHasNoSpec) {
  absl::StatusOr<std::optional<FireSpec>> bare =
      FireSpecFromProto(FireFromText(R"pb(name: "f" emission_particles_per_s: 500)pb"));
  ASSERT_THAT(bare, IsOk());
  EXPECT_FALSE(bare->has_value());
  absl::StatusOr<std::optional<FireSpec>> empty = FireSpecFromProto(smoke::v1::Fire());
  ASSERT_THAT(empty, IsOk());
  EXPECT_FALSE(empty->has_value());
}

TEST(FireSpecTest, FuelFieldsWithoutAnHrrAreAnError) {
  for (const char* field : {"convective_fraction: 0.7", "soot_yield_kg_per_kg: 0.05",
                            "heat_of_combustion_kj_per_kg: 46000", "extinguish_decay_s: 0"}) {
    SCOPED_TRACE(field);
    EXPECT_THAT(FireSpecFromProto(FireFromText(std::string("emission_particles_per_s: 10 ") + field)),
                StatusIs(kBad, "hrr: required when"));
  }
}

}  // namespace
}  // namespace smoke::physics
