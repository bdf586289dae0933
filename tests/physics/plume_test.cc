#include "server/physics/plume.h"

#include <cmath>
#include <limits>

#include "gtest/gtest.h"
#include "server/physics/hrr_curve.h"

namespace smoke::physics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(PlumeTest, AmbientAirDensityIsTheIdealGasValue) {
  // 101325 * 0.0289647 / (8.314462618 * 293.15) = 1.2041 kg/m^3.
  EXPECT_NEAR(AirDensityKgPerM3(kAmbientTemperatureK), 1.2041, 1e-4);
  // At 100 C: 1.2041 * 293.15 / 373.15 = 0.9459.
  EXPECT_NEAR(AirDensityKgPerM3(373.15), 0.9459, 1e-4);
  // Proportional to pressure.
  EXPECT_NEAR(AirDensityKgPerM3(kAmbientTemperatureK, 2.0 * kAmbientPressurePa), 2.4082, 1e-4);
}

TEST(PlumeTest, FlameHeightOfA100KwFire) {
  // Qc = 0.7 * 100 = 70 kW; L = 0.166 * 70^0.4 = 0.166 * 5.4706 = 0.9081 m.
  EXPECT_NEAR(MeanFlameHeightM(ConvectiveHrrKw(100.0)), 0.9081, 1e-4);
  EXPECT_DOUBLE_EQ(MeanFlameHeightM(0.0), 0.0);
  EXPECT_DOUBLE_EQ(MeanFlameHeightM(-5.0), 0.0);
  EXPECT_TRUE(std::isnan(MeanFlameHeightM(kNaN)));
}

TEST(PlumeTest, MassFlowAboveTheFlame) {
  // Qc = 70 kW, z = 2 m > L = 0.908 m:
  //   0.071 * 70^(1/3) * 2^(5/3) + 0.0018 * 70 = 0.071 * 4.1213 * 3.1748 + 0.126 = 1.0550 kg/s.
  EXPECT_NEAR(PlumeMassFlowKgPerS(70.0, 2.0), 1.0550, 1e-4);
}

TEST(PlumeTest, MassFlowWithinTheFlame) {
  // Qc = 70 kW, z = 0.5 m < L: 0.032 * 70^0.6 * 0.5 = 0.032 * 12.796 * 0.5 = 0.2047 kg/s.
  EXPECT_NEAR(PlumeMassFlowKgPerS(70.0, 0.5), 0.2047, 1e-4);
}

TEST(PlumeTest, MassFlowBranchesMeetWithinOnePercentAtTheFlameHeight) {
  // At z = L the branches give 0.032 * 0.166 Qc = 0.005312 Qc and
  // (0.071 * 0.166^(5/3) + 0.0018) Qc = 0.005359 Qc: 0.90 % apart, for every Qc.
  for (double qc_kw : {10.0, 70.0, 700.0, 7000.0}) {
    const double l_m = MeanFlameHeightM(qc_kw);
    const double below = PlumeMassFlowKgPerS(qc_kw, l_m);
    const double above = PlumeMassFlowKgPerS(qc_kw, l_m * (1.0 + 1e-12));
    EXPECT_NEAR(below, 0.005312 * qc_kw, 0.000001 * qc_kw);
    EXPECT_NEAR(above / below, 1.0090, 1e-4) << "Qc = " << qc_kw;
  }
}

TEST(PlumeTest, MassFlowGrowsWithHeight) {
  double previous = 0.0;
  for (double z_m = 0.05; z_m < 10.0; z_m += 0.05) {
    const double m = PlumeMassFlowKgPerS(70.0, z_m);
    EXPECT_GT(m, previous) << "z = " << z_m;
    previous = m;
  }
}

TEST(PlumeTest, NoFireOrNoHeightMeansNoPlume) {
  EXPECT_DOUBLE_EQ(PlumeMassFlowKgPerS(0.0, 2.0), 0.0);
  EXPECT_DOUBLE_EQ(PlumeMassFlowKgPerS(-1.0, 2.0), 0.0);
  EXPECT_DOUBLE_EQ(PlumeMassFlowKgPerS(70.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(PlumeMassFlowKgPerS(70.0, -1.0), 0.0);
  EXPECT_TRUE(std::isnan(PlumeMassFlowKgPerS(kNaN, 2.0)));
  EXPECT_TRUE(std::isnan(PlumeMassFlowKgPerS(70.0, kNaN)));
}

TEST(PlumeTest, VolumeFlowAndTemperatureRiseOfTheLayer) {
  // 1.0550 kg/s: at ambient 1.0550 / 1.2041 = 0.8762 m^3/s; it carries Qc = 70 kW, so
  // dT = 70 / (1.0550 * 1.0) = 66.35 K; at 293.15 + 66.35 K its volume is larger by
  // (359.50 / 293.15): 1.0745 m^3/s.
  const double m = PlumeMassFlowKgPerS(70.0, 2.0);
  EXPECT_NEAR(SmokeVolumeFlowM3PerS(m, kAmbientTemperatureK), 0.8762, 1e-4);
  const double dt_k = PlumeTemperatureRiseK(70.0, m);
  EXPECT_NEAR(dt_k, 66.35, 0.01);
  EXPECT_NEAR(SmokeVolumeFlowM3PerS(m, kAmbientTemperatureK + dt_k), 1.0745, 1e-4);
  // Qc = m cp dT: energy is conserved whatever cp.
  EXPECT_NEAR(PlumeTemperatureRiseK(70.0, m, 1.2) * m * 1.2, 70.0, 1e-9);

  EXPECT_DOUBLE_EQ(PlumeTemperatureRiseK(0.0, m), 0.0);
  EXPECT_TRUE(std::isinf(PlumeTemperatureRiseK(70.0, 0.0)));
}

TEST(PlumeTest, HeskestadVirtualOrigin) {
  // Q = 100 kW, D = 0.5 m: 0.083 * 100^0.4 - 1.02 * 0.5 = 0.5237 - 0.51 = 0.0137 m.
  EXPECT_NEAR(HeskestadVirtualOriginM(100.0, 0.5), 0.0137, 1e-4);
  // A wide, weak fire has its origin below the fuel.
  EXPECT_LT(HeskestadVirtualOriginM(100.0, 2.0), 0.0);
}

TEST(PlumeTest, CeilingJetFollowsAlpertAndTurnsFromZeroOnTheAxis) {
  // 0.195 * 100^(1/3) * 3^(1/2) / 1^(5/6) = 1.568 m/s at 1 m under a 3 m ceiling.
  EXPECT_NEAR(CeilingJetVelocityMPerS(100.0, 3.0, 1.0), 1.568, 1e-3);
  // U ~ r^(-5/6) beyond the turning region.
  EXPECT_NEAR(CeilingJetVelocityMPerS(100.0, 3.0, 2.0) / CeilingJetVelocityMPerS(100.0, 3.0, 1.0),
              std::pow(0.5, 5.0 / 6.0), 1e-9);
  // Q^(1/3): eight times the fire, twice the speed.
  EXPECT_NEAR(CeilingJetVelocityMPerS(800.0, 3.0, 1.0), 2.0 * CeilingJetVelocityMPerS(100.0, 3.0, 1.0),
              1e-9);
  // At the edge of the turning region (r = 0.15 H) the two published branches meet within 2 %.
  const double turning_m = 0.15 * 3.0;
  const double edge = CeilingJetVelocityMPerS(100.0, 3.0, turning_m);
  EXPECT_NEAR(edge, 0.96 * std::cbrt(100.0 / 3.0), 1e-9);
  EXPECT_NEAR(CeilingJetVelocityMPerS(100.0, 3.0, 1.0001 * turning_m), edge, 0.02 * edge);
  // Inside it the radial flow grows from nothing on the axis.
  EXPECT_EQ(CeilingJetVelocityMPerS(100.0, 3.0, 0.0), 0.0);
  EXPECT_NEAR(CeilingJetVelocityMPerS(100.0, 3.0, 0.5 * turning_m), 0.5 * edge, 1e-9);
  // No fire, no ceiling, nonsense: no jet.
  EXPECT_EQ(CeilingJetVelocityMPerS(0.0, 3.0, 1.0), 0.0);
  EXPECT_EQ(CeilingJetVelocityMPerS(-5.0, 3.0, 1.0), 0.0);
  EXPECT_EQ(CeilingJetVelocityMPerS(100.0, 0.0, 1.0), 0.0);
  EXPECT_EQ(CeilingJetVelocityMPerS(100.0, 3.0, -1.0), 0.0);
  EXPECT_EQ(CeilingJetVelocityMPerS(kNaN, 3.0, 1.0), 0.0);
  EXPECT_EQ(CeilingJetVelocityMPerS(100.0, 3.0, kNaN), 0.0);
}

}  // namespace
}  // namespace smoke::physics
