#include "server/physics/hrr_curve.h"

#include <cmath>
#include <limits>
#include <vector>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace smoke::physics {
namespace {

using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The curve is continuous at `t_s`: the values just before and just after agree within
// `tol_kw` (the slope times the 2e-6 s gap is far below it).
void ExpectContinuousAt(const HrrCurve& curve, double t_s, double tol_kw = 1e-3) {
  EXPECT_NEAR(curve.HrrKw(t_s - 1e-6), curve.HrrKw(t_s + 1e-6), tol_kw) << "at t = " << t_s;
  EXPECT_NEAR(curve.HrrKw(t_s), curve.HrrKw(t_s + 1e-6), tol_kw) << "at t = " << t_s;
}

TEST(HrrCurveTest, TSquaredClassesReach1055KwAtTheirNamedTimes) {
  // 1055 kW (1000 Btu/s) at 600 / 300 / 150 / 75 s:
  //   0.00293 * 600^2 = 1054.8, 0.01172 * 300^2 = 1054.8,
  //   0.0469 * 150^2 = 1055.25, 0.1876 * 75^2 = 1055.25.
  struct Case {
    TSquaredClass growth;
    double t_s;
  };
  for (const Case& c : {Case{TSquaredClass::kSlow, 600.0}, Case{TSquaredClass::kMedium, 300.0},
                        Case{TSquaredClass::kFast, 150.0}, Case{TSquaredClass::kUltraFast, 75.0}}) {
    SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve curve, HrrCurve::TSquared(c.growth, 5000.0));
    EXPECT_NEAR(curve.HrrKw(c.t_s), 1055.0, 0.5) << "t = " << c.t_s;
  }
  EXPECT_DOUBLE_EQ(TSquaredAlphaKwPerS2(TSquaredClass::kFast), 0.0469);
}

TEST(HrrCurveTest, TSquaredGrowsQuadraticallyThenHoldsThePeak) {
  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve curve, HrrCurve::TSquared(TSquaredClass::kFast, 1000.0));
  EXPECT_DOUBLE_EQ(curve.HrrKw(0.0), 0.0);
  EXPECT_NEAR(curve.HrrKw(100.0), 469.0, 1e-9);  // 0.0469 * 100^2
  // Peak at sqrt(1000 / 0.0469) = 146.02 s; flat after.
  const double t_peak_s = std::sqrt(1000.0 / 0.0469);
  EXPECT_NEAR(t_peak_s, 146.02, 0.01);
  ExpectContinuousAt(curve, t_peak_s);
  EXPECT_DOUBLE_EQ(curve.HrrKw(t_peak_s + 1.0), 1000.0);
  EXPECT_DOUBLE_EQ(curve.HrrKw(1e6), 1000.0);
  EXPECT_DOUBLE_EQ(curve.HrrKw(-5.0), 0.0);
  EXPECT_TRUE(std::isnan(curve.HrrKw(kNaN)));
}

TEST(HrrCurveTest, SteadyRampsLinearlyToItsValue) {
  // The closed-room FDS reference: 100 kW reached linearly over 2 s.
  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve curve, HrrCurve::Steady(100.0, 2.0));
  EXPECT_DOUBLE_EQ(curve.HrrKw(0.0), 0.0);
  EXPECT_DOUBLE_EQ(curve.HrrKw(1.0), 50.0);
  EXPECT_DOUBLE_EQ(curve.HrrKw(2.0), 100.0);
  EXPECT_DOUBLE_EQ(curve.HrrKw(180.0), 100.0);
  ExpectContinuousAt(curve, 2.0);

  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve instant, HrrCurve::Steady(100.0));
  EXPECT_DOUBLE_EQ(instant.HrrKw(0.0), 100.0);
  EXPECT_DOUBLE_EQ(instant.HrrKw(-1.0), 0.0);
}

TEST(HrrCurveTest, LinearRampClimbsAtItsRateToThePeak) {
  // 10 kW/s to 500 kW: 200 kW at 20 s, the peak at 50 s.
  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve curve, HrrCurve::LinearRamp(10.0, 500.0));
  EXPECT_DOUBLE_EQ(curve.HrrKw(20.0), 200.0);
  EXPECT_DOUBLE_EQ(curve.HrrKw(50.0), 500.0);
  EXPECT_DOUBLE_EQ(curve.HrrKw(60.0), 500.0);
  ExpectContinuousAt(curve, 50.0);
}

TEST(HrrCurveTest, TableInterpolatesAndHoldsItsEnds) {
  SMOKE_ASSERT_OK_AND_ASSIGN(
      HrrCurve curve, HrrCurve::Table({{0.0, 0.0}, {10.0, 100.0}, {20.0, 100.0}, {30.0, 0.0}}));
  EXPECT_DOUBLE_EQ(curve.HrrKw(5.0), 50.0);    // halfway up 0 -> 100
  EXPECT_DOUBLE_EQ(curve.HrrKw(15.0), 100.0);  // plateau
  EXPECT_DOUBLE_EQ(curve.HrrKw(25.0), 50.0);   // halfway down
  EXPECT_DOUBLE_EQ(curve.HrrKw(40.0), 0.0);    // last value holds
  for (double t_s : {10.0, 20.0, 30.0}) ExpectContinuousAt(curve, t_s);

  // Before the first time the first value holds.
  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve late, HrrCurve::Table({{5.0, 20.0}, {15.0, 40.0}}));
  EXPECT_DOUBLE_EQ(late.HrrKw(0.0), 20.0);
  EXPECT_DOUBLE_EQ(late.HrrKw(10.0), 30.0);
  EXPECT_DOUBLE_EQ(late.HrrKw(99.0), 40.0);

  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve single, HrrCurve::Table({{0.0, 7.0}}));
  EXPECT_DOUBLE_EQ(single.HrrKw(3.0), 7.0);
}

TEST(HrrCurveTest, ExtinguishDecaysLinearlyFromTheCurrentValue) {
  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve growing, HrrCurve::TSquared(TSquaredClass::kFast, 1000.0));
  // Out at 100 s (469 kW, see above), to 0 over 50 s: 234.5 kW at 125 s, 0 from 150 s.
  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve curve, growing.Extinguish(100.0, 50.0));
  EXPECT_TRUE(curve.extinguished());
  EXPECT_FALSE(growing.extinguished());  // the original is unchanged
  EXPECT_NEAR(curve.HrrKw(90.0), 0.0469 * 90.0 * 90.0, 1e-9);
  EXPECT_NEAR(curve.HrrKw(100.0), 469.0, 1e-9);
  EXPECT_NEAR(curve.HrrKw(125.0), 234.5, 1e-9);
  EXPECT_DOUBLE_EQ(curve.HrrKw(150.0), 0.0);
  EXPECT_DOUBLE_EQ(curve.HrrKw(500.0), 0.0);
  ExpectContinuousAt(curve, 100.0, 0.01);  // the t^2 slope, 9.4 kW/s, times 2e-6 s
  ExpectContinuousAt(curve, 150.0);

  // Zero decay: out at once.
  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve steady, HrrCurve::Steady(100.0));
  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve doused, steady.Extinguish(60.0, 0.0));
  EXPECT_DOUBLE_EQ(doused.HrrKw(59.999), 100.0);
  EXPECT_DOUBLE_EQ(doused.HrrKw(60.0), 0.0);
}

TEST(HrrCurveTest, ReigniteRestartsTheGrowthAndStaysContinuous) {
  // 100 kW over a 10 s ramp; out at 60 s over 20 s; re-ignited at 70 s.
  //   70 s: decay 100 * (1 - 10/20) = 50, ramp 0   -> 50
  //   72 s: decay 40,                  ramp 20  -> 40
  //   75 s: decay 25,                  ramp 50  -> 50
  //   85 s: decay 0,                   ramp 100 -> 100
  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve steady, HrrCurve::Steady(100.0, 10.0));
  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve out, steady.Extinguish(60.0, 20.0));
  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve curve, out.Reignite(70.0));
  EXPECT_FALSE(curve.extinguished());
  EXPECT_DOUBLE_EQ(curve.HrrKw(65.0), 75.0);
  EXPECT_DOUBLE_EQ(curve.HrrKw(70.0), 50.0);
  EXPECT_DOUBLE_EQ(curve.HrrKw(72.0), 40.0);
  EXPECT_DOUBLE_EQ(curve.HrrKw(75.0), 50.0);
  EXPECT_DOUBLE_EQ(curve.HrrKw(85.0), 100.0);
  for (double t_s = 55.0; t_s < 90.0; t_s += 0.25) ExpectContinuousAt(curve, t_s);

  // And out again, at once, at 100 s.
  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve twice, curve.Extinguish(100.0, 0.0));
  EXPECT_DOUBLE_EQ(twice.HrrKw(99.0), 100.0);
  EXPECT_DOUBLE_EQ(twice.HrrKw(101.0), 0.0);
  EXPECT_DOUBLE_EQ(twice.HrrKw(85.0), 100.0);  // earlier history unchanged
}

TEST(HrrCurveTest, FactoriesRejectBadFieldsByName) {
  const auto kBad = absl::StatusCode::kInvalidArgument;
  EXPECT_THAT(HrrCurve::Steady(kNaN), StatusIs(kBad, "hrr_kw"));
  EXPECT_THAT(HrrCurve::Steady(kInf), StatusIs(kBad, "hrr_kw"));
  EXPECT_THAT(HrrCurve::Steady(-1.0), StatusIs(kBad, "hrr_kw"));
  EXPECT_THAT(HrrCurve::Steady(100.0, -1.0), StatusIs(kBad, "ramp_s"));
  EXPECT_THAT(HrrCurve::Steady(100.0, kNaN), StatusIs(kBad, "ramp_s"));
  EXPECT_THAT(HrrCurve::Steady(0.0), IsOk());

  EXPECT_THAT(HrrCurve::TSquared(0.0, 100.0), StatusIs(kBad, "alpha_kw_per_s2"));
  EXPECT_THAT(HrrCurve::TSquared(-0.1, 100.0), StatusIs(kBad, "alpha_kw_per_s2"));
  EXPECT_THAT(HrrCurve::TSquared(kNaN, 100.0), StatusIs(kBad, "alpha_kw_per_s2"));
  EXPECT_THAT(HrrCurve::TSquared(kInf, 100.0), StatusIs(kBad, "alpha_kw_per_s2"));
  EXPECT_THAT(HrrCurve::TSquared(0.1, -5.0), StatusIs(kBad, "peak_kw"));
  EXPECT_THAT(HrrCurve::TSquared(TSquaredClass::kFast, kInf), StatusIs(kBad, "peak_kw"));

  EXPECT_THAT(HrrCurve::LinearRamp(0.0, 100.0), StatusIs(kBad, "rate_kw_per_s"));
  EXPECT_THAT(HrrCurve::LinearRamp(kNaN, 100.0), StatusIs(kBad, "rate_kw_per_s"));
  EXPECT_THAT(HrrCurve::LinearRamp(1.0, kNaN), StatusIs(kBad, "peak_kw"));
  EXPECT_THAT(HrrCurve::LinearRamp(1.0, -1.0), StatusIs(kBad, "peak_kw"));
}

TEST(HrrCurveTest, TableRejectsBadRowsByIndex) {
  const auto kBad = absl::StatusCode::kInvalidArgument;
  EXPECT_THAT(HrrCurve::Table({}), StatusIs(kBad, "points must not be empty"));
  EXPECT_THAT(HrrCurve::Table({{-1.0, 0.0}}), StatusIs(kBad, "points[0].t_s"));
  EXPECT_THAT(HrrCurve::Table({{0.0, 0.0}, {kNaN, 1.0}}), StatusIs(kBad, "points[1].t_s"));
  EXPECT_THAT(HrrCurve::Table({{0.0, 0.0}, {kInf, 1.0}}), StatusIs(kBad, "points[1].t_s"));
  EXPECT_THAT(HrrCurve::Table({{0.0, 0.0}, {0.0, 1.0}}),
              StatusIs(kBad, "points[1].t_s must be > points[0].t_s"));
  EXPECT_THAT(HrrCurve::Table({{0.0, 0.0}, {5.0, 1.0}, {3.0, 1.0}}),
              StatusIs(kBad, "points[2].t_s must be > points[1].t_s"));
  EXPECT_THAT(HrrCurve::Table({{0.0, -1.0}}), StatusIs(kBad, "points[0].hrr_kw"));
  EXPECT_THAT(HrrCurve::Table({{0.0, 0.0}, {1.0, kNaN}}), StatusIs(kBad, "points[1].hrr_kw"));
  EXPECT_THAT(HrrCurve::Table({{0.0, 0.0}, {1.0, kInf}}), StatusIs(kBad, "points[1].hrr_kw"));
}

TEST(HrrCurveTest, EventsRejectBadTimesAndWrongState) {
  const auto kBad = absl::StatusCode::kInvalidArgument;
  const auto kState = absl::StatusCode::kFailedPrecondition;
  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve burning, HrrCurve::Steady(100.0));
  EXPECT_THAT(burning.Extinguish(kNaN, 10.0), StatusIs(kBad, "extinguish_s"));
  EXPECT_THAT(burning.Extinguish(-1.0, 10.0), StatusIs(kBad, "extinguish_s"));
  EXPECT_THAT(burning.Extinguish(10.0, -1.0), StatusIs(kBad, "decay_s"));
  EXPECT_THAT(burning.Extinguish(10.0, kInf), StatusIs(kBad, "decay_s"));
  EXPECT_THAT(burning.Reignite(10.0), StatusIs(kState, "burning"));

  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve out, burning.Extinguish(10.0, 5.0));
  EXPECT_THAT(out.Extinguish(20.0, 5.0), StatusIs(kState, "already extinguished"));
  EXPECT_THAT(out.Reignite(10.0), IsOk());  // an equal time takes effect right after
  EXPECT_THAT(out.Reignite(5.0), StatusIs(kBad, "reignite_s"));
  EXPECT_THAT(out.Reignite(kNaN), StatusIs(kBad, "reignite_s"));

  SMOKE_ASSERT_OK_AND_ASSIGN(HrrCurve again, out.Reignite(30.0));
  EXPECT_THAT(again.Extinguish(29.0, 1.0), StatusIs(kBad, "extinguish_s"));
  EXPECT_THAT(again.Extinguish(30.0, 1.0), IsOk());
  EXPECT_THAT(again.Extinguish(31.0, 1.0), IsOk());
}

TEST(HrrCurveTest, MassRatesFollowTheHeatOfCombustion) {
  // 100 kW of the default fuel: Qc = 70 kW; 100 / 46000 = 2.174e-3 kg/s of fuel;
  // 0.05 * that = 1.087e-4 kg/s of soot.
  EXPECT_DOUBLE_EQ(ConvectiveHrrKw(100.0), 70.0);
  EXPECT_NEAR(MassBurningRateKgPerS(100.0), 2.1739e-3, 1e-7);
  EXPECT_NEAR(SootMassRateKgPerS(100.0), 1.0870e-4, 1e-8);
  EXPECT_DOUBLE_EQ(SootMassRateKgPerS(100.0, 0.1, 20000.0), 5e-4);
  // The closed-room FDS reference makes 20.0 g of soot in 179 s at 100 kW; the defaults give
  // 1.087e-4 * 179 = 19.5 g, within 3 %.
  EXPECT_NEAR(SootMassRateKgPerS(100.0) * 179.0, 0.0200, 0.0200 * 0.03);
}

}  // namespace
}  // namespace smoke::physics
