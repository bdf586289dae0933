#include "server/physics/nfpa92_filling.h"

#include <cmath>

#include "gtest/gtest.h"

namespace smoke::physics {
namespace {

// A 10 m high space of 1000 m^2 (A / H^2 = 10).
constexpr FillingSpace kHall{10.0, 1000.0};

TEST(Nfpa92FillingTest, SteadyCorrelationByHand) {
  // t Q^(1/3) H^(-4/3) / (A / H^2) = 120 * 10 * 10^(-4/3) / 10 = 5.570; z / H = 1.11 - 0.28 ln
  // 5.570 = 0.6291.
  EXPECT_NEAR(Nfpa92SteadyLayerHeightM(kHall, 1000.0, 120.0), 6.291, 0.002);
}

TEST(Nfpa92FillingTest, TSquaredCorrelationByHand) {
  // Fast growth, tg = sqrt(1055 / 0.0469) = 149.98 s; t tg^(-2/5) H^(-4/5) (A / H^2)^(-3/5) =
  // 1.0730 at 200 s; z / H = 0.91 * 1.0730^(-1.45) = 0.8216.
  EXPECT_NEAR(Nfpa92TSquaredLayerHeightM(kHall, 0.0469, 200.0), 8.216, 0.003);
}

TEST(Nfpa92FillingTest, HeightIsTheCeilingBeforeALayerAndFallsMonotonically) {
  EXPECT_EQ(Nfpa92SteadyLayerHeightM(kHall, 1000.0, 0.0), 10.0);
  EXPECT_EQ(Nfpa92TSquaredLayerHeightM(kHall, 0.0469, 0.0), 10.0);
  double last_steady = 10.0, last_tsq = 10.0;
  for (double t = 5.0; t < 600.0; t += 5.0) {
    const double steady = Nfpa92SteadyLayerHeightM(kHall, 1000.0, t);
    const double tsq = Nfpa92TSquaredLayerHeightM(kHall, 0.0469, t);
    EXPECT_LE(steady, last_steady);
    EXPECT_LE(tsq, last_tsq);
    last_steady = steady;
    last_tsq = tsq;
  }
}

TEST(Nfpa92FillingTest, ValidityEndsWhereTheLayerReachesAFifthOfTheHeight) {
  const double steady_s = Nfpa92SteadyValidUntilS(kHall, 1000.0);
  EXPECT_NEAR(Nfpa92SteadyLayerHeightM(kHall, 1000.0, 0.99 * steady_s), 2.0, 0.05);
  EXPECT_GT(Nfpa92SteadyLayerHeightM(kHall, 1000.0, 0.9 * steady_s), 2.0);
  EXPECT_EQ(Nfpa92SteadyLayerHeightM(kHall, 1000.0, 2.0 * steady_s), 2.0);  // clamped
  const double tsq_s = Nfpa92TSquaredValidUntilS(kHall, 0.0469);
  EXPECT_NEAR(Nfpa92TSquaredLayerHeightM(kHall, 0.0469, 0.99 * tsq_s), 2.0, 0.05);
  EXPECT_GT(Nfpa92TSquaredLayerHeightM(kHall, 0.0469, 0.9 * tsq_s), 2.0);
}

TEST(Nfpa92FillingTest, ABiggerFireFillsFasterAndAWiderSpaceSlower) {
  EXPECT_LT(Nfpa92SteadyLayerHeightM(kHall, 4000.0, 120.0),
            Nfpa92SteadyLayerHeightM(kHall, 1000.0, 120.0));
  EXPECT_GT(Nfpa92SteadyLayerHeightM({10.0, 1400.0}, 1000.0, 120.0),
            Nfpa92SteadyLayerHeightM(kHall, 1000.0, 120.0));
}

}  // namespace
}  // namespace smoke::physics
