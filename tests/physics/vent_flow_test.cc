#include "server/physics/vent_flow.h"

#include <cmath>
#include <vector>

#include "gtest/gtest.h"
#include "server/physics/plume.h"

namespace smoke::physics {
namespace {

// The FDS reference door (../shared/reference/fds/door): 0.875 m wide, 2 m high, at the floor.
constexpr VentOpening kDoor{0.0, 2.0, 0.875};

TEST(VentFlowTest, NeutralPlaneSplitsTheOpeningByTheCubeRootOfTheTemperatureRatio) {
  EXPECT_DOUBLE_EQ(NeutralPlaneM(kDoor, 1.0), 1.0);  // no layer: mid-height
  const double n = NeutralPlaneM(kDoor, 1.5);
  EXPECT_NEAR((kDoor.head_m - n) / (n - kDoor.sill_m), std::cbrt(1.5), 1e-12);
  EXPECT_LT(NeutralPlaneM(kDoor, 2.0), n);  // a hotter layer pushes it down
}

TEST(VentFlowTest, FdsDoorOutflowMatchesWhatFdsPasses) {
  // FDS's door room from 90 s on: upper layer at about 78 C, interface 0.6 m, 0.77 kg/s out.
  const double r = (kAmbientTemperatureK + 58.0) / kAmbientTemperatureK;
  const double m = VentOutflowKgPerS(kDoor, r, 0.6);
  EXPECT_NEAR(m, 0.77, 0.15 * 0.77);
}

TEST(VentFlowTest, OnlyTheLayerAboveTheNeutralPlaneAndTheInterfaceLeaves) {
  const double r = 1.3;
  const double n = NeutralPlaneM(kDoor, r);
  const double full = VentOutflowKgPerS(kDoor, r, 0.0);
  EXPECT_GT(full, 0.0);
  EXPECT_DOUBLE_EQ(VentOutflowKgPerS(kDoor, r, n - 0.3), full);  // interface below N: all of it
  // An interface between N and the head cuts off the part below it: (head - N)^1.5 - (a - N)^1.5.
  const double a = n + 0.4;
  EXPECT_NEAR(VentOutflowKgPerS(kDoor, r, a) / full,
              1.0 - std::pow(a - n, 1.5) / std::pow(kDoor.head_m - n, 1.5), 1e-12);
  EXPECT_EQ(VentOutflowKgPerS(kDoor, r, kDoor.head_m), 0.0);  // the layer has not reached it
  EXPECT_EQ(VentOutflowKgPerS(kDoor, 1.0, 0.0), 0.0);          // no buoyancy, no outflow
  EXPECT_EQ(VentOutflowKgPerS({0.0, 2.0, 0.0}, r, 0.0), 0.0);  // no width
  // Linear in width.
  EXPECT_NEAR(VentOutflowKgPerS({0.0, 2.0, 1.75}, r, 0.0), 2.0 * full, 1e-12);
}

TEST(VentFlowTest, ThroughputIsTheLayerMassTheDoorPassesAtTheTemperatureItHeatsItTo) {
  const double qc = 70.0;  // 100 kW, 70 % convective
  const VentThroughput t = LayerVentThroughput({kDoor}, qc, 0.6);
  EXPECT_NEAR(t.temperature_rise_k, qc / (t.mass_flow_kg_per_s * kAirSpecificHeatKjPerKgK), 1e-9);
  const double r = 1.0 + t.temperature_rise_k / kAmbientTemperatureK;
  EXPECT_NEAR(VentOutflowKgPerS(kDoor, r, 0.6), t.mass_flow_kg_per_s, 1e-9);
  EXPECT_NEAR(t.volume_flow_m3_per_s,
              t.mass_flow_kg_per_s / AirDensityKgPerM3(kAmbientTemperatureK * r), 1e-9);
  // Adiabatic, so above FDS's 0.77 kg/s (which loses a third of its heat to the walls), and
  // far above NFPA 92's plume at the 0.6 m interface (0.27 kg/s).
  EXPECT_GT(t.mass_flow_kg_per_s, 0.77);
  EXPECT_LT(t.mass_flow_kg_per_s, 1.1);
  EXPECT_GT(t.mass_flow_kg_per_s, 3.0 * PlumeMassFlowKgPerS(qc, 0.6));
  // A bigger fire heats the layer more and so drives more through the same door.
  EXPECT_GT(LayerVentThroughput({kDoor}, 2.0 * qc, 0.6).mass_flow_kg_per_s, t.mass_flow_kg_per_s);
  // Two doors pass more than one.
  EXPECT_GT(LayerVentThroughput({kDoor, kDoor}, qc, 0.6).mass_flow_kg_per_s,
            1.5 * t.mass_flow_kg_per_s);
}

TEST(VentFlowTest, WallsTakeTheirShareOfTheHeatSoTheDoorPassesLessOfACoolerLayer) {
  const double qc = 70.0;
  // FDS's reference door room: 4 x 3 x 4 m, interface 0.6 m: the ceiling and the walls above it.
  const double area_m2 = 16.0 + 16.0 * (3.0 - 0.6);
  const double loss = WallLossKwPerK(area_m2);
  EXPECT_NEAR(loss, area_m2 * kWallHeatTransferWPerM2K / 1000.0, 1e-12);
  const VentThroughput adiabatic = LayerVentThroughput({kDoor}, qc, 0.6);
  const VentThroughput t = LayerVentThroughput({kDoor}, qc, 0.6, loss);
  // The steady energy balance: what the door carries out plus what the walls take.
  const double cp = kAirSpecificHeatKjPerKgK;
  EXPECT_NEAR(t.mass_flow_kg_per_s * cp * t.layer_rise_k + loss * t.layer_rise_k, qc, 1e-6);
  EXPECT_NEAR(VentOutflowKgPerS(kDoor, 1.0 + t.layer_rise_k / kAmbientTemperatureK, 0.6),
              t.mass_flow_kg_per_s, 1e-9);
  // The delivered gas is hotter than the layer it feeds; the layer cooler than an adiabatic one.
  EXPECT_NEAR(t.temperature_rise_k, qc / (t.mass_flow_kg_per_s * cp), 1e-9);
  EXPECT_GT(t.temperature_rise_k, t.layer_rise_k);
  EXPECT_LT(t.layer_rise_k, adiabatic.layer_rise_k);
  EXPECT_DOUBLE_EQ(adiabatic.layer_rise_k, adiabatic.temperature_rise_k);
  // FDS passes 0.77 kg/s at a 55 K layer rise through this door.
  EXPECT_LT(t.mass_flow_kg_per_s, adiabatic.mass_flow_kg_per_s);
  EXPECT_NEAR(t.mass_flow_kg_per_s, 0.77, 0.1);
  EXPECT_NEAR(t.layer_rise_k, 55.0, 10.0);
}

TEST(VentFlowTest, ALeakPassesWhatItCanAtTheHottestLayer) {
  const VentOpening leak{0.0, 0.25, 0.25};
  const VentThroughput t = LayerVentThroughput({leak}, 70.0, 0.0, /*wall_loss_kw_per_k=*/0.0, 500.0);
  EXPECT_DOUBLE_EQ(t.temperature_rise_k, 500.0);
  EXPECT_DOUBLE_EQ(t.mass_flow_kg_per_s,
                   VentOutflowKgPerS(leak, 1.0 + 500.0 / kAmbientTemperatureK, 0.0));
  EXPECT_LT(t.mass_flow_kg_per_s, 0.02);
}

TEST(VentFlowTest, NothingVentsWithoutAFireAnOpeningOrALayerAtTheOpening) {
  EXPECT_EQ(LayerVentThroughput({kDoor}, 0.0, 0.6).mass_flow_kg_per_s, 0.0);
  EXPECT_EQ(LayerVentThroughput({}, 70.0, 0.6).mass_flow_kg_per_s, 0.0);
  const VentThroughput above = LayerVentThroughput({kDoor}, 70.0, 2.5);
  EXPECT_EQ(above.mass_flow_kg_per_s, 0.0);
  EXPECT_EQ(above.volume_flow_m3_per_s, 0.0);
}

}  // namespace
}  // namespace smoke::physics
