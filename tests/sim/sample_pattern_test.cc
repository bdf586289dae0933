#include "server/sim/sample_pattern.h"

#include <cmath>
#include <set>
#include <tuple>

#include "gtest/gtest.h"

namespace smoke::sim {
namespace {

TEST(SamplePatternTest, HasFortySixDistinctNonZeroVectors) {
  std::set<std::tuple<int, int, int>> seen;
  for (const SampleVector& s : SamplePattern()) {
    EXPECT_FALSE(s.dx == 0 && s.dy == 0 && s.dz == 0);
    seen.insert({s.dx, s.dy, s.dz});
  }
  EXPECT_EQ(seen.size(), 46u);
}

TEST(SamplePatternTest, LevelsHoldTwentySixFourteenAndSix) {
  int per_level[4] = {0, 0, 0, 0};
  for (const SampleVector& s : SamplePattern()) ++per_level[s.level];
  EXPECT_EQ(per_level[1], 26);
  EXPECT_EQ(per_level[2], 14);
  EXPECT_EQ(per_level[3], 6);
  EXPECT_EQ(SampleCountForLevels(1), 26);
  EXPECT_EQ(SampleCountForLevels(2), 40);
  EXPECT_EQ(SampleCountForLevels(3), 46);
}

TEST(SamplePatternTest, OrderedByLevelSoThatAPrefixSelectsLevels) {
  const auto& pattern = SamplePattern();
  for (int levels = 1; levels <= 3; ++levels) {
    for (int j = 0; j < kSampleCount; ++j) {
      EXPECT_EQ(j < SampleCountForLevels(levels), pattern[j].level <= levels) << j;
    }
  }
}

TEST(SamplePatternTest, EachLevelIsSymmetricAndAtItsDistance) {
  for (int level = 1; level <= 3; ++level) {
    int sum[3] = {0, 0, 0};
    for (const SampleVector& s : SamplePattern()) {
      if (s.level != level) continue;
      sum[0] += s.dx, sum[1] += s.dy, sum[2] += s.dz;
      // Chebyshev distance equals the level: level 1 is the 3x3x3 shell, and so on.
      EXPECT_EQ(std::max({std::abs(s.dx), std::abs(s.dy), std::abs(s.dz)}), level);
    }
    EXPECT_EQ(sum[0], 0);
    EXPECT_EQ(sum[1], 0);
    EXPECT_EQ(sum[2], 0);
  }
}

TEST(SamplePatternTest, UpAndDownWeightsFollowTheVerticalComponent) {
  for (const SampleVector& s : SamplePattern()) {
    const float len = std::sqrt(static_cast<float>(s.dx * s.dx + s.dy * s.dy + s.dz * s.dz));
    if (s.dy > 0) {
      EXPECT_FLOAT_EQ(s.up, static_cast<float>(s.dy) / len);
      EXPECT_EQ(s.down, 0.0f);
    } else if (s.dy < 0) {
      EXPECT_FLOAT_EQ(s.down, static_cast<float>(-s.dy) / len);
      EXPECT_EQ(s.up, 0.0f);
    } else {
      EXPECT_EQ(s.up + s.down, 0.0f);
    }
  }
}

// G(k) = sum_j w_j s_a sin(k s_a) over the first `count` samples, for a density ripple
// cos(k x_a) along axis a: how far the sampled gradient pushes particles from its crests.
double AxisResponse(int count, int axis, double k, bool weighted) {
  double g = 0.0;
  for (int j = 0; j < count; ++j) {
    const SampleVector& s = SamplePattern()[j];
    const int d = axis == 0 ? s.dx : (axis == 1 ? s.dy : s.dz);
    g += (weighted ? static_cast<double>(s.weight) : 1.0) * d * std::sin(k * d);
  }
  return g;
}

TEST(SamplePatternTest, LevelWeightsKeepTheAxisResponseDiffusiveAtEveryWavelength) {
  EXPECT_EQ(SamplePattern()[0].weight, 1.0f);
  EXPECT_EQ(SamplePattern()[SampleCountForLevels(1)].weight, kLevelTwoWeight);
  EXPECT_EQ(SamplePattern()[kSampleCount - 1].weight, 1.0f);
  for (int levels = 1; levels <= kMaxSampleLevels; ++levels) {
    const int count = SampleCountForLevels(levels);
    for (int axis = 0; axis < 3; ++axis) {
      for (int i = 1; i <= 200; ++i) {
        const double k = M_PI * i / 200.0;
        EXPECT_GE(AxisResponse(count, axis, k, true), -1e-5) << levels << " " << axis << " " << k;
      }
    }
  }
  // Level 2: G = 18 sin k (1 + cos k), exactly the smoothed level-1 response.
  EXPECT_NEAR(AxisResponse(40, 1, 2.5, true), 18.0 * std::sin(2.5) * (1.0 + std::cos(2.5)), 1e-5);
  // Unweighted, cell-scale ripples (wavelength 2.5 cells) would grow: the stripes.
  EXPECT_LT(AxisResponse(40, 1, 2.5, false), -8.0);
  EXPECT_LT(AxisResponse(46, 1, 2.5, false), -2.0);
}

}  // namespace
}  // namespace smoke::sim
