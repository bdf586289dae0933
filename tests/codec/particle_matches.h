// gtest checks of a decoded particle batch against the synthetic particles it was encoded from
// (tests/codec/codec_test_data.h), shared by the particle codec suites.
#ifndef SMOKE_TESTS_CODEC_PARTICLE_MATCHES_H_
#define SMOKE_TESTS_CODEC_PARTICLE_MATCHES_H_

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <set>
#include <unordered_map>

#include "codec/particle_codec.h"
#include "gtest/gtest.h"
#include "tests/codec/codec_test_data.h"

namespace smoke::codec::testing {

// float rounding of a dequantised position in a 4 m room
inline constexpr double kFloatSlackM = 1e-6;

// Checks every decoded particle against its source (found by id) within the stated bounds
// (positions: max_position_error_m; heat: half a step of its heat_bits), and that the batch holds
// exactly the particles `expected_ids` (all of `src` when empty).
inline void ExpectMatches(const DecodedParticles& d, const SyntheticParticles& src, bool with_soot,
                          std::set<uint32_t> expected_ids = {}) {
  std::unordered_map<uint32_t, size_t> index;
  for (size_t i = 0; i < src.size(); ++i) index[src.id[i]] = i;
  if (expected_ids.empty()) expected_ids.insert(src.id.begin(), src.id.end());
  ASSERT_EQ(d.size(), expected_ids.size());
  std::set<uint32_t> got;
  const double bound = d.max_position_error_m + kFloatSlackM;
  const double heat_bound = 1.0 / (2.0 * ((1 << d.heat_bits) - 1)) + 1e-6;  // 8 bits: 1/510
  for (size_t i = 0; i < d.size(); ++i) {
    ASSERT_TRUE(index.count(d.id[i])) << d.id[i];
    got.insert(d.id[i]);
    const size_t s = index[d.id[i]];
    ASSERT_LE(std::abs(d.x[i] - src.x[s]), bound) << "id " << d.id[i];
    ASSERT_LE(std::abs(d.y[i] - src.y[s]), bound) << "id " << d.id[i];
    ASSERT_LE(std::abs(d.z[i] - src.z[s]), bound) << "id " << d.id[i];
    ASSERT_LE(std::abs(d.heat[i] - src.heat[s]), heat_bound) << "id " << d.id[i];
    if (with_soot) {
      ASSERT_EQ(d.soot_kg[i], src.soot_kg[s]);
    }
  }
  EXPECT_EQ(got, expected_ids);
}

}  // namespace smoke::codec::testing

#endif  // SMOKE_TESTS_CODEC_PARTICLE_MATCHES_H_
