#include "server/sim/space_surface.h"

#include "gtest/gtest.h"
#include "server/sim/room_observer.h"
#include "tests/sim/sim_test_util.h"
#include "tests/support/status_matchers.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::AddOpening;
using ::smoke::testing::MakeRoom;

TEST(SpaceSurfaceTest, ABoxRoomIsBoundedByItsSixWallsAndTheLayerByWhatIsAboveIt) {
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap map, CellMap::Build(MakeRoom(4.0, 3.0, 4.0, 0.25)));
  const std::vector<SpaceSurface> surfaces = SpaceSurfaces(map);
  ASSERT_EQ(surfaces.size(), 1u);
  const SpaceSurface& s = surfaces[0];
  EXPECT_NEAR(s.volume_m3, 48.0, 1e-9);
  EXPECT_NEAR(s.area_m2(), 2.0 * (16.0 + 12.0 + 12.0), 1e-9);
  EXPECT_NEAR(s.AreaAboveM2(0.0), s.area_m2(), 1e-9);
  // Under the ceiling: the ceiling, then the walls above the interface with it.
  EXPECT_NEAR(s.AreaAboveM2(3.0), 16.0, 1e-9);
  EXPECT_NEAR(s.AreaAboveM2(2.9), 16.0 + 16.0 * 0.1, 1e-9);
  EXPECT_NEAR(s.AreaAboveM2(0.6), 16.0 + 16.0 * 2.4, 1e-9);
  EXPECT_NEAR(s.AreaAboveM2(-1.0), s.area_m2(), 1e-9);
  EXPECT_NEAR(s.AreaAboveM2(5.0), 0.0, 1e-9);
  // rho_a cp (V / A) / hw.
  EXPECT_NEAR(s.WallCoolingTimeS(), 1.2 * 1005.0 * 0.6 / 10.0, 1e-9);
}

TEST(SpaceSurfaceTest, AnOpenDoorIsNotWallAClosedOneIs) {
  smoke::v1::Room room = MakeRoom(4.0, 3.0, 4.0, 0.25);
  AddOpening(&room, "door", smoke::v1::WALL_X_MAX, 1.5, 2.5, 0.0, 2.0, /*open=*/true);
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap open_map, CellMap::Build(room));
  room.mutable_openings(0)->set_open(false);
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap closed_map, CellMap::Build(room));
  EXPECT_NEAR(SpaceSurfaces(closed_map)[0].area_m2() - SpaceSurfaces(open_map)[0].area_m2(), 2.0,
              1e-9);
  // The door lies below 2 m: the layer above it does not see the difference.
  EXPECT_NEAR(SpaceSurfaces(open_map)[0].AreaAboveM2(2.0),
              SpaceSurfaces(closed_map)[0].AreaAboveM2(2.0), 1e-9);
}

TEST(ObservedTemperatureTest, ParticlesMixByMassAsGasesDoAtConstantPressure) {
  // A particle at ambient stands for one particle of air; one born 293.15 K hotter for half.
  EXPECT_DOUBLE_EQ(ParticleAirMass(0.0), 1.0);
  EXPECT_NEAR(ParticleAirMass(293.15), 0.5, 1e-12);
  // Particles all alike read their own rise in a full cell, whatever their birth rise.
  const double m = ParticleAirMass(300.0);
  EXPECT_NEAR(MixedRiseK(4 * m * 80.0, 4 * m, 4.0, 4.0), 80.0, 1e-9);
  EXPECT_NEAR(MixedRiseK(6 * m * 80.0, 6 * m, 6.0, 4.0), 80.0, 1e-9);
  // One hot and one cool particle, full cell (rho0 2): the enthalpy-weighted mean, below the
  // arithmetic one (the hot one holds less gas).
  const double hot = ParticleAirMass(500.0);
  const double cool = ParticleAirMass(50.0);
  const double mixed = MixedRiseK(hot * 500.0 + cool * 50.0, hot + cool, 2.0, 2.0);
  EXPECT_NEAR(mixed, (hot * 500.0 + cool * 50.0) / (hot + cool), 1e-9);
  EXPECT_LT(mixed, 0.5 * (500.0 + 50.0));
  EXPECT_GT(mixed, 50.0);
  // A cell short of rho0 is partly clear air at ambient.
  EXPECT_NEAR(MixedRiseK(m * 80.0, m, 1.0, 4.0), m * 80.0 / (m + 3.0), 1e-9);
  EXPECT_EQ(MixedRiseK(0.0, 0.0, 0.0, 0.0), 0.0);
}

}  // namespace
}  // namespace smoke::sim
