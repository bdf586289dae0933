#include "server/sim/room_observer.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "server/physics/tenability.h"
#include "server/sim/simulation.h"
#include "tests/sim/sim_test_util.h"
#include "tests/support/status_matchers.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::IsOk;
using ::smoke::testing::SmallPhysicalFireScenario;

constexpr double kRoomM = 1.5;

smoke::v1::Probe* AddProbe(smoke::v1::Scenario* s, const std::string& name, double x, double y,
                           double z) {
  smoke::v1::Probe* probe = s->add_probes();
  probe->set_name(name);
  probe->mutable_position_m()->set_x(x);
  probe->mutable_position_m()->set_y(y);
  probe->mutable_position_m()->set_z(z);
  return probe;
}

// The small physical-fire room (1.5 m cube, 0.125 m cells, fire at floor centre) with probes:
// "plume" over the fire under the ceiling, "corner" low in a corner, "sign" where "plume" is but
// for a light-emitting sign, and "deaf" with a detector that needs a near-opaque path.
smoke::v1::Scenario ObservedRoom(double hrr_kw) {
  smoke::v1::Scenario s = SmallPhysicalFireScenario(smoke::v1::BACKEND_CPU, hrr_kw);
  AddProbe(&s, "plume", 0.75, 1.3, 0.75);
  AddProbe(&s, "corner", 0.2, 0.2, 0.2);
  AddProbe(&s, "sign", 0.75, 1.3, 0.75)->set_visibility_factor(8.0);
  AddProbe(&s, "deaf", 0.75, 1.3, 0.75)->set_detector_obscuration_percent_per_m(99.9);
  return s;
}

struct Observed {
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<RoomObserver> observer;
};

Observed Start(const smoke::v1::Scenario& s) {
  Observed o;
  absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(s);
  EXPECT_THAT(sim, IsOk());
  if (!sim.ok()) return o;
  o.sim = *std::move(sim);
  o.observer = std::make_unique<RoomObserver>(s.probes(), o.sim->cells());
  return o;
}

TEST(RoomObserverTest, RoomWithoutAFireIsClearAndAtAmbient) {
  smoke::v1::Scenario s = ObservedRoom(30.0);
  s.mutable_fires(0)->set_ignited(false);
  Observed o = Start(s);
  ASSERT_NE(o.sim, nullptr);
  for (const double t : {0.0, 1.0}) {
    ASSERT_THAT(o.sim->RunUntil(t), IsOk());
    SMOKE_ASSERT_OK_AND_ASSIGN(const RoomObservation seen, o.observer->Observe(*o.sim));
    SCOPED_TRACE(t);
    EXPECT_DOUBLE_EQ(seen.time_s, t);
    EXPECT_EQ(seen.counters.alive, 0);
    ASSERT_EQ(seen.profile.size(), 12u);
    for (size_t j = 0; j < seen.profile.size(); ++j) {
      EXPECT_NEAR(seen.profile[j].y_m, (static_cast<double>(j) + 0.5) * 0.125, 1e-12);
      EXPECT_EQ(seen.profile[j].soot_kg_m3, 0.0);
      EXPECT_NEAR(seen.profile[j].temperature_c, kAmbientTemperatureC, 1e-12);
    }
    EXPECT_DOUBLE_EQ(seen.layer_height_m, kRoomM);  // no layer yet
    EXPECT_DOUBLE_EQ(seen.layer_height_thermal_m, kRoomM);
    EXPECT_NEAR(seen.upper_temperature_c, kAmbientTemperatureC, 1e-9);
    EXPECT_NEAR(seen.lower_temperature_c, kAmbientTemperatureC, 1e-9);
    ASSERT_EQ(seen.probes.size(), 4u);
    for (const ProbeObservation& p : seen.probes) {
      SCOPED_TRACE(p.name);
      EXPECT_EQ(p.soot_kg_m3, 0.0);
      EXPECT_EQ(p.visibility_m, physics::kMaxVisibilityM);
      EXPECT_EQ(p.optical_density_per_m, 0.0);
      EXPECT_NEAR(p.temperature_c, kAmbientTemperatureC, 1e-12);
      EXPECT_FALSE(p.detector_activated);
      EXPECT_FALSE(p.detector_activated_s.has_value());
    }
    ASSERT_EQ(seen.fires.size(), 1u);
    EXPECT_FALSE(seen.fires[0].burning);
  }
}

TEST(RoomObserverTest, ProbeVisibilityIsJinsOverTheSootItReads) {
  Observed o = Start(ObservedRoom(30.0));
  ASSERT_NE(o.sim, nullptr);
  ASSERT_THAT(o.sim->RunUntil(3.0), IsOk());
  SMOKE_ASSERT_OK_AND_ASSIGN(const RoomObservation seen, o.observer->Observe(*o.sim));
  const double h = o.sim->cells().cell_size_m();
  const double soot_per_count = o.sim->soot_per_particle_kg() / (h * h * h);
  ASSERT_EQ(seen.probes.size(), 4u);
  EXPECT_EQ(seen.probes[0].name, "plume");
  EXPECT_EQ(seen.probes[1].name, "corner");
  for (size_t i = 0; i < seen.probes.size(); ++i) {
    const ProbeObservation& p = seen.probes[i];
    SCOPED_TRACE(p.name);
    const double c = p.name == "sign" ? 8.0 : 3.0;
    EXPECT_NEAR(p.soot_kg_m3, p.particles_per_cell * soot_per_count, 1e-12 * p.soot_kg_m3);
    const double k = 8700.0 * p.soot_kg_m3;
    EXPECT_NEAR(p.visibility_m, k > 0.0 ? std::min(30.0, c / k) : 30.0, 1e-9);
    EXPECT_NEAR(p.optical_density_per_m, k / std::log(10.0), 1e-9);
    EXPECT_NEAR(p.obscuration_percent_per_m, 100.0 * (1.0 - std::exp(-k)), 1e-9);
  }
  // The smoke is there: the probe in the plume sees less than 30 m, and farther to a
  // light-emitting sign (same place, same soot).
  const ProbeObservation& plume = seen.probes[0];
  const ProbeObservation& sign = seen.probes[2];
  ASSERT_GT(plume.soot_kg_m3, 0.0);
  EXPECT_EQ(sign.soot_kg_m3, plume.soot_kg_m3);
  EXPECT_LT(plume.visibility_m, physics::kMaxVisibilityM);
  EXPECT_NEAR(sign.visibility_m, std::min(30.0, plume.visibility_m * 8.0 / 3.0), 1e-9);
}

TEST(RoomObserverTest, ProfileSootAddsUpToTheRoomsSoot) {
  Observed o = Start(ObservedRoom(30.0));
  ASSERT_NE(o.sim, nullptr);
  const CellMap& cells = o.sim->cells();
  const double layer_volume_m3 =
      cells.nx() * cells.nz() * std::pow(cells.cell_size_m(), 3);  // every cell free
  for (const double t : {1.0, 2.5}) {
    ASSERT_THAT(o.sim->RunUntil(t), IsOk());
    SMOKE_ASSERT_OK_AND_ASSIGN(const RoomObservation seen, o.observer->Observe(*o.sim));
    SCOPED_TRACE(t);
    double soot_kg = 0.0;
    double particles = 0.0;
    for (const ProfileLayer& layer : seen.profile) {
      soot_kg += layer.soot_kg_m3 * layer_volume_m3;
      particles += layer.particles_per_cell * cells.nx() * cells.nz();
    }
    ASSERT_GT(seen.soot.in_room_kg, 0.0);
    EXPECT_NEAR(soot_kg, seen.soot.in_room_kg, 1e-9 * seen.soot.in_room_kg);
    EXPECT_NEAR(particles, static_cast<double>(seen.counters.alive), 1e-6);
    // The observation carries the simulation's own books.
    EXPECT_EQ(seen.soot.produced_kg, o.sim->soot().produced_kg);
    EXPECT_EQ(seen.counters.emitted, o.sim->counters().emitted);
    ASSERT_EQ(seen.fires.size(), 1u);
    EXPECT_EQ(seen.fires[0].hrr_kw, o.sim->fires()[0].hrr_kw);
  }
}

TEST(RoomObserverTest, BurningFireWarmsTheRoomAboveAmbient) {
  Observed o = Start(ObservedRoom(30.0));
  ASSERT_NE(o.sim, nullptr);
  // The smoke moves at most 0.6 m/s (speed_scale_m_per_s): by 4 s it fills the 1.5 m room.
  ASSERT_THAT(o.sim->RunUntil(4.0), IsOk());
  SMOKE_ASSERT_OK_AND_ASSIGN(const RoomObservation seen, o.observer->Observe(*o.sim));
  const ProbeObservation& plume = seen.probes[0];
  EXPECT_GT(plume.temperature_c, kAmbientTemperatureC + 1.0);
  EXPECT_GE(seen.probes[1].temperature_c, kAmbientTemperatureC);
  // Warmest under the ceiling, never below ambient anywhere.
  EXPECT_GT(seen.profile.back().temperature_c, kAmbientTemperatureC + 1.0);
  for (const ProfileLayer& layer : seen.profile) {
    EXPECT_GE(layer.temperature_c, kAmbientTemperatureC);
  }
  EXPECT_GT(seen.upper_temperature_c, kAmbientTemperatureC + 1.0);
  EXPECT_GE(seen.lower_temperature_c, kAmbientTemperatureC - 1e-9);
  EXPECT_GT(seen.upper_temperature_c, seen.lower_temperature_c);
  // The plume's smoke is no hotter than the flame tip it is capped at.
  EXPECT_LE(plume.temperature_c, kAmbientTemperatureC + physics::kMaxSmokeTemperatureRiseK);
}

TEST(RoomObserverTest, LayerHeightsStayInsideTheRoom) {
  Observed o = Start(ObservedRoom(30.0));
  ASSERT_NE(o.sim, nullptr);
  for (const double t : {0.5, 1.5, 3.0}) {
    ASSERT_THAT(o.sim->RunUntil(t), IsOk());
    SMOKE_ASSERT_OK_AND_ASSIGN(const RoomObservation seen, o.observer->Observe(*o.sim));
    SCOPED_TRACE(t);
    EXPECT_GE(seen.layer_height_m, 0.0);
    EXPECT_LE(seen.layer_height_m, kRoomM);
    EXPECT_GE(seen.layer_height_thermal_m, 0.0);
    EXPECT_LE(seen.layer_height_thermal_m, kRoomM);
  }
  // By 3 s the layer has formed under the ceiling.
  SMOKE_ASSERT_OK_AND_ASSIGN(const RoomObservation seen, o.observer->Observe(*o.sim));
  EXPECT_LT(seen.layer_height_m, kRoomM);
}

TEST(RoomObserverTest, DetectorActivationIsLatchedWithItsTime) {
  Observed o = Start(ObservedRoom(30.0));
  ASSERT_NE(o.sim, nullptr);
  std::optional<double> first_s;
  for (double t = 0.0; t <= 4.0 + 1e-9; t += 0.25) {
    ASSERT_THAT(o.sim->RunUntil(t), IsOk());
    SMOKE_ASSERT_OK_AND_ASSIGN(const RoomObservation seen, o.observer->Observe(*o.sim));
    const ProbeObservation& plume = seen.probes[0];
    SCOPED_TRACE(seen.time_s);
    const bool over =
        plume.obscuration_percent_per_m >= physics::kUl268ObscurationPercentPerM;
    if (over) {
      EXPECT_TRUE(plume.detector_activated);
    }
    if (!first_s.has_value() && over) first_s = seen.time_s;
    if (!first_s.has_value()) {
      EXPECT_FALSE(plume.detector_activated);
    }
    // Once activated, the time is the first observation's and stays so.
    EXPECT_EQ(plume.detector_activated_s, first_s);
    // The 99.9 %/m detector never goes off in this room.
    EXPECT_FALSE(seen.probes[3].detector_activated);
    EXPECT_FALSE(seen.probes[3].detector_activated_s.has_value());
  }
  ASSERT_TRUE(first_s.has_value()) << "the detector over a 30 kW fire never activated";
  EXPECT_GT(*first_s, 0.0);
  EXPECT_LT(*first_s, 4.0);
  // The latch is the observer's: one that starts watching now dates the activation now (its
  // resolution is the interval between its observations).
  smoke::v1::Scenario s = ObservedRoom(30.0);
  RoomObserver late(s.probes(), o.sim->cells());
  SMOKE_ASSERT_OK_AND_ASSIGN(const RoomObservation seen, late.Observe(*o.sim));
  if (seen.probes[0].detector_activated) {
    EXPECT_EQ(seen.probes[0].detector_activated_s, std::optional<double>(o.sim->time_s()));
  }
}

}  // namespace
}  // namespace smoke::sim
