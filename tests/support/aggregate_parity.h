// Test helper: two simulations of the same scenario on different backends agree in aggregate.
//
// Trajectories of single particles decorrelate between backends whose arithmetic differs in the
// last bit, so runs are compared the way an observer sees them: the vertical profile within 15 %
// of the reference's peak in every cell layer, the layer height (at half the target density)
// within two cells, and the same number of emitted particles.
#ifndef SMOKE_TESTS_SUPPORT_AGGREGATE_PARITY_H_
#define SMOKE_TESTS_SUPPORT_AGGREGATE_PARITY_H_

#include <algorithm>
#include <cstdint>
#include <vector>

#include "gtest/gtest.h"
#include "server/sim/simulation.h"
#include "server/sim/vertical_profile.h"

namespace smoke::testing {

inline void ExpectSameAggregates(const sim::Simulation& reference, const sim::Simulation& other) {
  std::vector<uint32_t> counts_ref, counts_other;
  ASSERT_TRUE(reference.solver().ReadDensity(&counts_ref).ok());
  ASSERT_TRUE(other.solver().ReadDensity(&counts_other).ok());
  const std::vector<double> pr = sim::VerticalProfile(reference.cells(), counts_ref);
  const std::vector<double> po = sim::VerticalProfile(other.cells(), counts_other);
  ASSERT_EQ(pr.size(), po.size());
  const double peak = *std::max_element(pr.begin(), pr.end());
  for (size_t j = 0; j < pr.size(); ++j) {
    EXPECT_NEAR(po[j], pr[j], 0.15 * peak) << "t=" << reference.time_s() << " layer " << j;
  }
  const double h = reference.cells().cell_size_m();
  const double threshold =
      sim::kLayerThresholdOfTarget * reference.params().target_particles_per_cell;
  EXPECT_NEAR(sim::LayerHeight(po, h, threshold), sim::LayerHeight(pr, h, threshold), 2 * h)
      << "t=" << reference.time_s();
  EXPECT_EQ(reference.counters().emitted, other.counters().emitted);
}

}  // namespace smoke::testing

#endif  // SMOKE_TESTS_SUPPORT_AGGREGATE_PARITY_H_
