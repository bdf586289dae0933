#include "server/physics/smoke_source.h"

#include <cmath>

#include "gtest/gtest.h"
#include "server/physics/fire_spec.h"
#include "server/physics/hrr_curve.h"
#include "server/physics/plume.h"

namespace smoke::physics {
namespace {

double RhoA() { return AirDensityKgPerM3(kAmbientTemperatureK); }

TEST(SmokeSourceTest, MassFlowIsNfpa92AtTheInterface) {
  // 100 kW, chi_c = 0.7: Qc = 70 kW; z = 2 m is above the flame (L = 0.908 m), so
  // m = 0.071 Qc^(1/3) z^(5/3) + 0.0018 Qc = 1.0550 kg/s.
  const SmokeProduction p = PlumeSmokeProduction(100.0, Fuel{}, 2.0);
  const double expected_m =
      0.071 * std::cbrt(70.0) * std::pow(2.0, 5.0 / 3.0) + 0.0018 * 70.0;
  EXPECT_DOUBLE_EQ(p.hrr_kw, 100.0);
  EXPECT_DOUBLE_EQ(p.convective_kw, 70.0);
  EXPECT_NEAR(p.mass_flow_kg_per_s, expected_m, 1e-12 * expected_m);
  EXPECT_NEAR(p.mass_flow_kg_per_s, 1.0550, 1e-4);
  // The adiabatic mixing temperature: Qc / (m cp) = 66.35 K, under the cap.
  EXPECT_NEAR(p.temperature_rise_k, 70.0 / (expected_m * kAirSpecificHeatKjPerKgK), 1e-9);
  EXPECT_LT(p.temperature_rise_k, kMaxSmokeTemperatureRiseK);
}

TEST(SmokeSourceTest, ConvectiveFractionScalesThePlume) {
  Fuel fuel;
  fuel.convective_fraction = 0.5;
  const SmokeProduction p = PlumeSmokeProduction(100.0, fuel, 2.0);
  EXPECT_DOUBLE_EQ(p.convective_kw, 50.0);
  EXPECT_NEAR(p.mass_flow_kg_per_s, PlumeMassFlowKgPerS(50.0, 2.0), 1e-12);
}

TEST(SmokeSourceTest, VolumeIsEntrainedAirPlusItsExpansionAndEqualsIdealGasAtThePlumeTemperature) {
  for (const double z : {0.5, 1.0, 2.0, 5.0}) {
    SCOPED_TRACE(z);
    const SmokeProduction p = PlumeSmokeProduction(100.0, Fuel{}, z);
    const double m = p.mass_flow_kg_per_s;
    const double rho_a = RhoA();
    const double expected =
        m / rho_a + 70.0 / (rho_a * kAirSpecificHeatKjPerKgK * kAmbientTemperatureK);
    EXPECT_NEAR(p.volume_flow_m3_per_s, expected, 1e-12 * expected);
    // The same as m / rho(T_p) with T_p = T_a + Qc / (m cp), the uncapped mixing temperature.
    const double t_p = kAmbientTemperatureK + 70.0 / (m * kAirSpecificHeatKjPerKgK);
    EXPECT_NEAR(p.volume_flow_m3_per_s, SmokeVolumeFlowM3PerS(m, t_p), 1e-9 * expected);
    EXPECT_NEAR(p.volume_flow_m3_per_s, m / AirDensityKgPerM3(t_p), 1e-9 * expected);
  }
  // 2 m: 1.0550 / 1.2041 + 70 / (1.2041 * 293.15) = 0.8762 + 0.1983 = 1.0745 m^3/s.
  EXPECT_NEAR(PlumeSmokeProduction(100.0, Fuel{}, 2.0).volume_flow_m3_per_s, 1.0745, 1e-3);
}

TEST(SmokeSourceTest, TemperatureIsCappedAtTheFlameTip) {
  // 5 cm above a 100 kW fire the plume has entrained 0.032 * 70^0.6 * 0.05 = 0.0205 kg/s: the
  // mixing temperature would be 3400 K above ambient.
  const SmokeProduction p = PlumeSmokeProduction(100.0, Fuel{}, 0.05);
  ASSERT_GT(70.0 / p.mass_flow_kg_per_s, kMaxSmokeTemperatureRiseK);
  EXPECT_DOUBLE_EQ(p.temperature_rise_k, kMaxSmokeTemperatureRiseK);
  EXPECT_DOUBLE_EQ(kMaxSmokeTemperatureRiseK, 500.0);
  // The cap is on the temperature only: the volume stays the entrained air plus its expansion.
  const double rho_a = RhoA();
  EXPECT_NEAR(p.volume_flow_m3_per_s,
              p.mass_flow_kg_per_s / rho_a +
                  70.0 / (rho_a * kAirSpecificHeatKjPerKgK * kAmbientTemperatureK),
              1e-12);
}

TEST(SmokeSourceTest, FireInsideTheLayerGivesOnlyTheExpansionVolume) {
  const double rho_a = RhoA();
  const double expansion = 70.0 / (rho_a * kAirSpecificHeatKjPerKgK * kAmbientTemperatureK);
  EXPECT_NEAR(expansion, 0.198, 1e-3);  // the header's 0.2 m^3/s at 70 kW convective
  for (const double z : {0.0, -0.5}) {
    SCOPED_TRACE(z);
    const SmokeProduction p = PlumeSmokeProduction(100.0, Fuel{}, z);
    EXPECT_EQ(p.mass_flow_kg_per_s, 0.0);
    EXPECT_NEAR(p.volume_flow_m3_per_s, expansion, 1e-12);
    EXPECT_DOUBLE_EQ(p.temperature_rise_k, kMaxSmokeTemperatureRiseK);
    EXPECT_GT(p.soot_kg_per_s, 0.0);  // the fire still makes soot
  }
}

TEST(SmokeSourceTest, SootIsTheYieldOfTheFuelBurnt) {
  // y_s Q / dHc = 0.05 * 100 / 46000 = 1.087e-4 kg/s, whatever the interface height.
  for (const double z : {0.0, 0.5, 3.0}) {
    EXPECT_NEAR(PlumeSmokeProduction(100.0, Fuel{}, z).soot_kg_per_s, 0.05 * 100.0 / 46000.0,
                1e-18);
  }
  Fuel fuel;
  fuel.soot_yield_kg_per_kg = 0.1;
  fuel.heat_of_combustion_kj_per_kg = 20000.0;
  EXPECT_NEAR(PlumeSmokeProduction(250.0, fuel, 1.0).soot_kg_per_s, 0.1 * 250.0 / 20000.0, 1e-15);
  fuel.soot_yield_kg_per_kg = 0.0;
  EXPECT_EQ(PlumeSmokeProduction(250.0, fuel, 1.0).soot_kg_per_s, 0.0);
}

TEST(SmokeSourceTest, NoHeatReleaseGivesNothing) {
  for (const double q : {0.0, -10.0}) {
    SCOPED_TRACE(q);
    const SmokeProduction p = PlumeSmokeProduction(q, Fuel{}, 2.0);
    EXPECT_EQ(p.hrr_kw, 0.0);
    EXPECT_EQ(p.convective_kw, 0.0);
    EXPECT_EQ(p.mass_flow_kg_per_s, 0.0);
    EXPECT_EQ(p.temperature_rise_k, 0.0);
    EXPECT_EQ(p.volume_flow_m3_per_s, 0.0);
    EXPECT_EQ(p.soot_kg_per_s, 0.0);
  }
}

}  // namespace
}  // namespace smoke::physics
