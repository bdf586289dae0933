#include "server/physics/tenability.h"

#include <cmath>
#include <limits>

#include "gtest/gtest.h"

namespace smoke::physics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(TenabilityTest, VisibilityMatchesTheClosedRoomFdsReference) {
  // Soot 3.8e-4 to 4.1e-4 kg/m^3 at 180 s; FDS reports 0.85 to 0.9 m.
  //   3 / (8700 * 3.8e-4) = 3 / 3.306 = 0.9074 m;  3 / (8700 * 4.1e-4) = 3 / 3.567 = 0.8410 m.
  EXPECT_NEAR(VisibilityM(3.8e-4), 0.9074, 1e-4);
  EXPECT_NEAR(VisibilityM(4.1e-4), 0.8410, 1e-4);
  // Each end within 0.01 m of FDS's range.
  EXPECT_NEAR(VisibilityM(3.8e-4), 0.9, 0.01);
  EXPECT_NEAR(VisibilityM(4.1e-4), 0.85, 0.01);
}

TEST(TenabilityTest, LightEmittingSignsAreSeenFarther) {
  // 8 / 3.306 = 2.4198 m.
  EXPECT_NEAR(VisibilityM(3.8e-4, SignKind::kLightEmitting), 2.4198, 1e-4);
  EXPECT_DOUBLE_EQ(VisibilityFactor(SignKind::kLightReflecting), 3.0);
  EXPECT_DOUBLE_EQ(VisibilityFactor(SignKind::kLightEmitting), 8.0);
}

TEST(TenabilityTest, VisibilityIsCappedAt30Metres) {
  // S = 30 m at 3 / (8700 * 30) = 1.1494e-5 kg/m^3.
  EXPECT_DOUBLE_EQ(VisibilityM(0.0), 30.0);
  EXPECT_DOUBLE_EQ(VisibilityM(-1.0), 30.0);
  EXPECT_DOUBLE_EQ(VisibilityM(1e-6), 30.0);  // 344.8 m uncapped
  EXPECT_DOUBLE_EQ(VisibilityM(1.1e-5), 30.0);
  EXPECT_LT(VisibilityM(1.2e-5), 30.0);
  EXPECT_NEAR(VisibilityM(1.2e-5), 3.0 / (8700.0 * 1.2e-5), 1e-12);  // 28.74 m
  EXPECT_TRUE(std::isnan(VisibilityM(kNaN)));
}

TEST(TenabilityTest, OpticalDensityAndObscuration) {
  // K = 8700 * 3.8e-4 = 3.306 /m; D = 3.306 / ln(10) = 1.4358 /m;
  // obscuration 100 * (1 - e^-3.306) = 96.33 %/m = 100 * (1 - 10^-D).
  EXPECT_NEAR(ExtinctionCoefficientPerM(3.8e-4), 3.306, 1e-9);
  EXPECT_NEAR(OpticalDensityPerM(3.8e-4), 1.4358, 1e-4);
  EXPECT_NEAR(ObscurationPercentPerM(3.8e-4), 96.33, 0.01);
  EXPECT_NEAR(ObscurationPercentPerM(3.8e-4),
              100.0 * (1.0 - std::pow(10.0, -OpticalDensityPerM(3.8e-4))), 1e-9);
  EXPECT_DOUBLE_EQ(OpticalDensityPerM(0.0), 0.0);
  EXPECT_DOUBLE_EQ(ObscurationPercentPerM(0.0), 0.0);
  EXPECT_DOUBLE_EQ(ObscurationPercentPerM(-1.0), 0.0);
}

TEST(TenabilityTest, DetectorActivatesAtOnePercentPerFoot) {
  // 1 %/ft over a metre: 100 * (1 - 0.99^(1 / 0.3048)) = 3.2436 %/m; reached at
  // rho_s = -ln(1 - 0.032436) / 8700 = 3.790e-6 kg/m^3.
  EXPECT_NEAR(kUl268ObscurationPercentPerM, 100.0 * (1.0 - std::pow(0.99, 1.0 / 0.3048)), 1e-4);
  EXPECT_FALSE(SmokeDetectorActivated(0.0));
  EXPECT_FALSE(SmokeDetectorActivated(3.7e-6));
  EXPECT_TRUE(SmokeDetectorActivated(3.9e-6));
  EXPECT_TRUE(SmokeDetectorActivated(3.8e-4));
  // A less sensitive detector (4 %/ft = 12.5 %/m, the UL 268 limit) needs more smoke.
  const double four_percent_per_ft = 100.0 * (1.0 - std::pow(0.96, 1.0 / 0.3048));
  EXPECT_FALSE(SmokeDetectorActivated(1e-5, four_percent_per_ft));
  EXPECT_TRUE(SmokeDetectorActivated(2e-5, four_percent_per_ft));
  EXPECT_FALSE(SmokeDetectorActivated(kNaN));
}

}  // namespace
}  // namespace smoke::physics
