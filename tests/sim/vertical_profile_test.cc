#include "server/sim/vertical_profile.h"

#include "gtest/gtest.h"
#include "tests/sim/sim_test_util.h"

namespace smoke::sim {
namespace {

TEST(LayerHeightTest, NoLayerAtTheThresholdReportsTheCeiling) {
  EXPECT_DOUBLE_EQ(LayerHeight({0.0, 0.0, 0.0, 0.0}, 0.5, 4.0), 2.0);
  EXPECT_DOUBLE_EQ(LayerHeight({3.9, 1.0, 2.0, 3.0}, 0.5, 4.0), 2.0);
}

TEST(LayerHeightTest, InterpolatesWhereTheProfileFallsBelowTheThreshold) {
  // Centres at 0.25, 0.75, 1.25, 1.75 m; threshold 4 between 6 (1.25 m) and 2 (0.75 m).
  EXPECT_DOUBLE_EQ(LayerHeight({0.0, 2.0, 6.0, 8.0}, 0.5, 4.0), 1.0);
  EXPECT_DOUBLE_EQ(LayerHeight({0.0, 2.0, 6.0, 8.0}, 0.5, 7.0), 1.5);
}

TEST(LayerHeightTest, ThinSmokeRightUnderTheCeilingDoesNotHideTheLayer) {
  // The top layer is below the threshold; the interface is the one under the layer at 1.25 m.
  EXPECT_DOUBLE_EQ(LayerHeight({0.0, 0.0, 8.0, 3.0}, 0.5, 4.0), 1.0);
}

TEST(LayerHeightTest, FullRoomReportsZero) {
  EXPECT_DOUBLE_EQ(LayerHeight({7.0, 8.0, 8.0, 8.0}, 0.5, 4.0), 0.0);
}

TEST(VerticalProfileTest, AveragesFreeCellsOfEachLayer) {
  smoke::v1::Room room = smoke::testing::MakeRoom(1.0, 1.0, 1.0, 0.5);
  smoke::v1::Box* block = room.add_obstacles();
  block->mutable_min_m()->set_x(0.0);
  block->mutable_min_m()->set_y(0.0);
  block->mutable_min_m()->set_z(0.0);
  block->mutable_max_m()->set_x(0.5);
  block->mutable_max_m()->set_y(0.5);
  block->mutable_max_m()->set_z(0.5);
  absl::StatusOr<CellMap> map = CellMap::Build(room);
  ASSERT_TRUE(map.ok());
  // x fastest, then y, then z; cell (0, 0, 0) is the obstacle.
  const std::vector<uint32_t> counts = {99, 3, 1, 1, 6, 0, 2, 2};
  const std::vector<double> profile = VerticalProfile(*map, counts);
  ASSERT_EQ(profile.size(), 2u);
  EXPECT_DOUBLE_EQ(profile[0], 3.0);   // (3 + 6 + 0) / 3: the obstacle cell is left out
  EXPECT_DOUBLE_EQ(profile[1], 1.5);   // (1 + 1 + 2 + 2) / 4
}

}  // namespace
}  // namespace smoke::sim
