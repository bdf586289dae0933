#include "server/sim/compression_flow.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "gtest/gtest.h"
#include "server/sim/cell_map.h"
#include "tests/sim/sim_test_util.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::MakeRoom;

CellMap Build(const smoke::v1::Room& room) {
  absl::StatusOr<CellMap> map = CellMap::Build(room);
  EXPECT_TRUE(map.ok()) << map.status();
  return *std::move(map);
}

// Interior counts: `per_cell` in every cell whose centre lies above `above_m`, 0 below.
std::vector<uint32_t> LayerCounts(const CellMap& cells, double above_m, uint32_t per_cell) {
  std::vector<uint32_t> counts(static_cast<size_t>(cells.interior_cells()), 0);
  size_t at = 0;
  for (int k = 0; k < cells.nz(); ++k) {
    for (int j = 0; j < cells.ny(); ++j) {
      for (int i = 0; i < cells.nx(); ++i, ++at) {
        if ((j + 0.5) * static_cast<double>(cells.cell_size_m()) > above_m) counts[at] = per_cell;
      }
    }
  }
  return counts;
}

TEST(CompressionFlowTest, PackedLayerDrainsThroughItsLowerBoundaryAtTheExcessRateAtAnyCellSize) {
  // A layer 1 m deep under the ceiling of a closed 2 x 3 x 2 m box at 1.5 rho0: its excess,
  // 0.5 of its volume, leaves through the interface over tau = 2 s, so the interface's face
  // velocity is 0.5 x 1 m / 2 s = 0.25 m/s down, whatever the cell size (discrete flux
  // conservation makes it exact up to the solver's tolerance); no horizontal flow.
  for (const double h : {0.25, 0.125}) {
    SCOPED_TRACE(::testing::Message() << "cell " << h << " m");
    const CellMap cells = Build(MakeRoom(2.0, 3.0, 2.0, h));
    CompressionFlow flow(cells);
    const std::vector<uint32_t> counts = LayerCounts(cells, 2.0, 6);
    EXPECT_GT(flow.Solve(counts, 4.0, 2.0), 0);
    std::vector<float> v;
    flow.Velocity(&v);
    const int bottom = static_cast<int>(std::lround(2.0 / h));  // the layer's lowest row
    for (const int i : {0, cells.nx() / 2, cells.nx() - 1}) {
      const int k = cells.nz() / 3;
      const size_t interior = static_cast<size_t>(
          i + cells.nx() * (bottom + static_cast<int64_t>(cells.ny()) * k));
      EXPECT_NEAR(flow.potential()[interior] / h, 0.25, 0.25 * 1e-2) << "column " << i;
      // The row below the layer has room: it takes half its top face's velocity.
      const float* below = v.data() + 3 * static_cast<size_t>(cells.Index(i, bottom - 1, k));
      EXPECT_NEAR(below[1], -0.125f, 0.125f * 1e-2f);
      EXPECT_NEAR(below[0], 0.0f, 1e-4f);
      EXPECT_NEAR(below[2], 0.0f, 1e-4f);
      // Under the ceiling no face passes flux upward, and the flow grows with depth.
      const float* top = v.data() + 3 * static_cast<size_t>(cells.Index(i, cells.ny() - 1, k));
      const float* mid = v.data() + 3 * static_cast<size_t>(cells.Index(i, bottom + 2, k));
      EXPECT_LT(top[1], 0.0f);
      EXPECT_LT(mid[1], top[1]);
    }
    // Nothing moves in the clear air well below the layer.
    const float* floor = v.data() + 3 * static_cast<size_t>(cells.Index(1, 0, 1));
    EXPECT_EQ(floor[1], 0.0f);
  }
}

TEST(CompressionFlowTest, VelocityScalesWithTheExcessAndInverselyWithTheRelaxationTime) {
  const CellMap cells = Build(MakeRoom(2.0, 2.0, 2.0, 0.25));
  CompressionFlow a(cells), b(cells), c(cells);
  a.Solve(LayerCounts(cells, 1.0, 6), 4.0, 1.0);   // excess 0.5
  b.Solve(LayerCounts(cells, 1.0, 8), 4.0, 1.0);   // excess 1
  c.Solve(LayerCounts(cells, 1.0, 6), 4.0, 2.0);   // excess 0.5 over twice the time
  std::vector<float> va, vb, vc;
  a.Velocity(&va);
  b.Velocity(&vb);
  c.Velocity(&vc);
  const size_t at = 3 * static_cast<size_t>(cells.Index(3, 3, 3)) + 1;
  ASSERT_LT(va[at], -0.05f);
  EXPECT_NEAR(vb[at], 2.0f * va[at], 1e-2f * std::fabs(va[at]));
  EXPECT_NEAR(vc[at], 0.5f * va[at], 1e-2f * std::fabs(va[at]));
}

TEST(CompressionFlowTest, UniformlyOverfullSealedRoomOnlyEvensOut) {
  // No cell has room and no opening lets gas out: the excess has nowhere to go, and a uniform
  // one has nothing to even out.
  const CellMap cells = Build(MakeRoom(1.0, 1.0, 1.0, 0.25));
  CompressionFlow flow(cells);
  flow.Solve(LayerCounts(cells, -1.0, 9), 4.0, 1.0);
  std::vector<float> v;
  flow.Velocity(&v);
  for (float x : v) ASSERT_NEAR(x, 0.0f, 1e-6f);
}

TEST(CompressionFlowTest, OverfullCellsNextToAnOpenOpeningDrainIntoIt) {
  // The whole room over-full, an open window in the x_max wall: the only way out is through it.
  smoke::v1::Room room = MakeRoom(2.0, 2.0, 2.0, 0.25);
  ::smoke::testing::AddOpening(&room, "window", smoke::v1::WALL_X_MAX, 0.5, 1.5, 0.5, 1.5, true);
  const CellMap cells = Build(room);
  CompressionFlow flow(cells);
  flow.Solve(LayerCounts(cells, -1.0, 6), 4.0, 1.0);
  std::vector<float> v;
  flow.Velocity(&v);
  const float* by_window = v.data() + 3 * static_cast<size_t>(cells.Index(cells.nx() - 1, 3, 3));
  const float* far_side = v.data() + 3 * static_cast<size_t>(cells.Index(0, 3, 3));
  EXPECT_GT(by_window[0], 0.1f);
  EXPECT_GT(far_side[0], 0.0f);
  EXPECT_GT(by_window[0], far_side[0]);
}

TEST(CompressionFlowTest, NothingOverfullGivesNoFlow) {
  const CellMap cells = Build(MakeRoom(1.0, 1.0, 1.0, 0.25));
  CompressionFlow flow(cells);
  EXPECT_EQ(flow.Solve(LayerCounts(cells, -1.0, 3), 4.0, 1.0), 0);  // below rho0: room left
  EXPECT_TRUE(flow.empty());
  std::vector<float> v;
  flow.Velocity(&v);
  ASSERT_EQ(v.size(), 3 * static_cast<size_t>(cells.padded_cells()));
  for (float x : v) ASSERT_EQ(x, 0.0f);
  // At rho0 every cell is full and none over-full: still no flow.
  flow.Solve(LayerCounts(cells, -1.0, 4), 4.0, 1.0);
  flow.Velocity(&v);
  for (float x : v) ASSERT_EQ(x, 0.0f);
}

TEST(CompressionFlowTest, SetPotentialRejectsAWrongLengthOrNonFiniteValues) {
  const CellMap cells = Build(MakeRoom(1.0, 1.0, 1.0, 0.25));
  CompressionFlow flow(cells);
  EXPECT_FALSE(flow.SetPotential(std::vector<double>(3, 0.0)));
  std::vector<double> bad(static_cast<size_t>(cells.interior_cells()), 0.0);
  bad[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(flow.SetPotential(bad));
  EXPECT_TRUE(flow.empty());
  bad[5] = 0.25;
  EXPECT_TRUE(flow.SetPotential(bad));
  EXPECT_FALSE(flow.empty());
}

}  // namespace
}  // namespace smoke::sim
