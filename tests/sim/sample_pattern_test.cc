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

}  // namespace
}  // namespace smoke::sim
