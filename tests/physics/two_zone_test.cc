#include "server/physics/two_zone.h"

#include <vector>

#include "gtest/gtest.h"

namespace smoke::physics {
namespace {

constexpr double kCellM = 0.125;
constexpr int kCells = 24;  // H = 3 m
constexpr double kHeightM = kCells * kCellM;

// `lower_k` in the cells below `interface_m`, `upper_k` above it.
std::vector<double> Step(double interface_m, double lower_k, double upper_k) {
  std::vector<double> t(kCells);
  for (int j = 0; j < kCells; ++j) {
    t[static_cast<size_t>(j)] = (j + 0.5) * kCellM < interface_m ? lower_k : upper_k;
  }
  return t;
}

TEST(TwoZoneTest, SharpStepRecoversItsInterfaceAndTemperatures) {
  for (const double interface_m : {0.5, 1.0, 2.0, 2.5}) {
    SCOPED_TRACE(interface_m);
    const TwoZone z = JanssensTranTwoZone(Step(interface_m, 293.15, 393.15), kCellM);
    EXPECT_NEAR(z.interface_m, interface_m, kCellM);
    EXPECT_NEAR(z.upper_k, 393.15, 1.0);
    EXPECT_NEAR(z.lower_k, 293.15, 1.0);
  }
}

TEST(TwoZoneTest, StepOnACellBoundaryIsExact) {
  // With T_l the lower layer's own temperature the method is exact for a two-layer profile.
  const TwoZone z = JanssensTranTwoZone(Step(2.0, 293.15, 473.15), kCellM);
  EXPECT_NEAR(z.interface_m, 2.0, 1e-9);
  EXPECT_NEAR(z.upper_k, 473.15, 1e-9);
  EXPECT_NEAR(z.lower_k, 293.15, 1e-9);
}

TEST(TwoZoneTest, UniformProfileHasNoLayer) {
  const TwoZone z = JanssensTranTwoZone(std::vector<double>(kCells, 300.0), kCellM);
  EXPECT_DOUBLE_EQ(z.interface_m, kHeightM);
  EXPECT_NEAR(z.upper_k, 300.0, 1e-9);
  EXPECT_NEAR(z.lower_k, 300.0, 1e-9);
}

TEST(TwoZoneTest, UpperLayerLessThanOneKelvinWarmerHasNoLayer) {
  const TwoZone z = JanssensTranTwoZone(Step(1.5, 293.15, 293.95), kCellM);
  EXPECT_DOUBLE_EQ(z.interface_m, kHeightM);
  // Both temperatures are then the mean of the whole profile.
  const double mean = (293.15 + 293.95) / 2.0;
  EXPECT_NEAR(z.upper_k, mean, 1e-9);
  EXPECT_NEAR(z.lower_k, mean, 1e-9);
  // A 2 K step is a layer.
  EXPECT_NEAR(JanssensTranTwoZone(Step(1.5, 293.15, 295.15), kCellM).interface_m, 1.5, kCellM);
}

TEST(TwoZoneTest, InterfaceStaysInsideTheRoom) {
  // Hot everywhere but the lowest cell: the interface is that cell's top.
  std::vector<double> t(kCells, 500.0);
  t[0] = 293.15;
  const TwoZone z = JanssensTranTwoZone(t, kCellM);
  EXPECT_NEAR(z.interface_m, kCellM, 1e-9);
  EXPECT_NEAR(z.upper_k, 500.0, 1e-6);
  // Cooler above than below (an inverted profile) never puts the interface outside [0, H].
  const TwoZone inverted = JanssensTranTwoZone(Step(1.5, 400.0, 300.0), kCellM);
  EXPECT_GE(inverted.interface_m, 0.0);
  EXPECT_LE(inverted.interface_m, kHeightM);
}

TEST(TwoZoneTest, EmptyProfileGivesZeros) {
  const TwoZone z = JanssensTranTwoZone({}, kCellM);
  EXPECT_EQ(z.interface_m, 0.0);
  EXPECT_EQ(z.upper_k, 0.0);
  EXPECT_EQ(z.lower_k, 0.0);
}

}  // namespace
}  // namespace smoke::physics
