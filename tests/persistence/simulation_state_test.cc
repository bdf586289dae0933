// Saving and restoring a Simulation (server/sim/simulation_state.h): a room restored from a save
// at t steps on exactly as the saved one does, particle for particle, bit for bit, on every CPU
// backend; and a state that does not fit the scenario is refused with the field named.
#include "server/sim/simulation_state.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/backends/backend_factory.h"
#include "server/scenario/scenario_loader.h"
#include "server/sim/room_observer.h"
#include "server/sim/simulation.h"
#include "tests/support/status_matchers.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::IsOk;
using ::smoke::testing::StatusIs;

// A 2 x 2 x 2 m room on 0.125 m cells: a t-squared fire that is put out at 1 s, re-lit at 1.5 s
// and set to 60 kW at 2.5 s; a bare source lit at 0.5 s; a door opened at 2 s (a side wall, so
// it gets a neutral plane); the turbulent kick on (its default). Events remain after 3 s, so
// a save at 3 s has scenario playback left to do.
constexpr char kScenario[] = R"pb(
  name: "persistence"
  room {
    name: "room"
    size_m { x: 2 y: 2 z: 2 }
    cell_size_m: 0.125
    openings {
      name: "door" kind: OPENING_KIND_DOOR wall: WALL_X_MAX
      u_min_m: 0.5 u_max_m: 1.5 v_min_m: 0 v_max_m: 1.75 open: false
    }
  }
  settings { seed: 11 particle_budget: 200000 }
  fires {
    name: "pan" position_m { x: 1 y: 0 z: 1 } area_m2: 0.0625 ignited: true
    hrr { t_squared { alpha_kw_per_s2: 20 peak_kw: 40 } }
    extinguish_decay_s: 0.4
  }
  fires {
    name: "bin" position_m { x: 0.5 y: 0 z: 0.5 } area_m2: 0.0625 ignited: false
    emission_particles_per_s: 900
  }
  probes { name: "head" position_m { x: 1 y: 1.6 z: 1 } }
  events { time_s: 0.5 ignite_fire { fire: "bin" } }
  events { time_s: 1.0 extinguish_fire { fire: "pan" } }
  events { time_s: 1.5 ignite_fire { fire: "pan" } }
  events { time_s: 2.0 set_opening { opening: "door" open: true } }
  events { time_s: 2.5 change_fire { fire: "pan" hrr_kw: 60 } }
  events { time_s: 3.5 extinguish_fire { fire: "pan" decay_s: 0.3 } }
  events { time_s: 3.8 change_fire { fire: "bin" emission_particles_per_s: 300 } }
  events { time_s: 4.1 ignite_fire { fire: "pan" } }
)pb";

smoke::v1::Scenario TestScenario(smoke::v1::Backend backend) {
  absl::StatusOr<smoke::v1::Scenario> scenario = scenario::ParseScenarioText(kScenario, "test");
  EXPECT_TRUE(scenario.ok()) << scenario.status();
  scenario->mutable_settings()->set_backend(backend);
  return *scenario;
}

// The particles ordered by id, so that backends free to reorder (the cpu one sorts by cell)
// compare as sets.
ParticleSet ById(const ParticleSet& in) {
  std::vector<size_t> order(in.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return in.id[a] < in.id[b]; });
  ParticleSet out;
  for (size_t i : order) out.push_back(in.x[i], in.y[i], in.z[i], in.heat[i], in.id[i]);
  return out;
}

template <typename T>
bool SameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

void ExpectSameParticles(const Simulation& a, const Simulation& b, const std::string& when) {
  ParticleSet pa;
  ParticleSet pb;
  ASSERT_THAT(a.solver().ReadParticles(&pa), IsOk());
  ASSERT_THAT(b.solver().ReadParticles(&pb), IsOk());
  ASSERT_GT(pa.size(), 100u) << when << ": the test needs smoke";
  pa = ById(pa);
  pb = ById(pb);
  ASSERT_EQ(pa.size(), pb.size()) << when;
  EXPECT_TRUE(SameBits(pa.id, pb.id)) << when;
  EXPECT_TRUE(SameBits(pa.x, pb.x)) << when;
  EXPECT_TRUE(SameBits(pa.y, pb.y)) << when;
  EXPECT_TRUE(SameBits(pa.z, pb.z)) << when;
  EXPECT_TRUE(SameBits(pa.heat, pb.heat)) << when;
}

void ExpectSameBookkeeping(const Simulation& a, const Simulation& b, const std::string& when) {
  EXPECT_EQ(a.step_index(), b.step_index()) << when;
  const SimCounters ca = a.counters();
  const SimCounters cb = b.counters();
  EXPECT_EQ(ca.emitted, cb.emitted) << when;
  EXPECT_EQ(ca.alive, cb.alive) << when;
  EXPECT_EQ(ca.exited, cb.exited) << when;
  EXPECT_EQ(ca.refused, cb.refused) << when;
  EXPECT_EQ(a.soot().produced_kg, b.soot().produced_kg) << when;
  EXPECT_EQ(a.soot().in_room_kg, b.soot().in_room_kg) << when;
  EXPECT_EQ(a.soot().exited_kg, b.soot().exited_kg) << when;
  EXPECT_EQ(a.interface_height_m(), b.interface_height_m()) << when;
  EXPECT_EQ(a.births().entries(), b.births().entries()) << when;
  const std::vector<FireReading> fa = a.fires();
  const std::vector<FireReading> fb = b.fires();
  ASSERT_EQ(fa.size(), fb.size());
  for (size_t f = 0; f < fa.size(); ++f) {
    EXPECT_EQ(fa[f].burning, fb[f].burning) << when << " fire " << fa[f].name;
    EXPECT_EQ(fa[f].hrr_kw, fb[f].hrr_kw) << when << " fire " << fa[f].name;
    EXPECT_EQ(fa[f].emission_particles_per_s, fb[f].emission_particles_per_s)
        << when << " fire " << fa[f].name;
  }
}

// Every backend, the GPU one included where it can run (llvmpipe counts).
SolverOptions Options() {
  SolverOptions options(2);
  options.factory = backends::AnySolverFactory();
  return options;
}

// Through the proto and its bytes, into a fresh simulation.
std::unique_ptr<Simulation> SaveAndRestore(const Simulation& sim,
                                           const smoke::v1::Scenario& scenario) {
  absl::StatusOr<SimulationState> state = sim.SaveState();
  EXPECT_TRUE(state.ok()) << state.status();
  smoke::v1::SavedSimulation proto;
  StateToProto(*state, &proto);
  smoke::v1::SavedSimulation parsed;
  EXPECT_TRUE(parsed.ParseFromString(proto.SerializeAsString()));
  absl::StatusOr<SimulationState> back = StateFromProto(parsed, 1'000'000);
  EXPECT_TRUE(back.ok()) << back.status();
  absl::StatusOr<std::unique_ptr<Simulation>> restored =
      Simulation::Restore(scenario, *back, Options());
  EXPECT_TRUE(restored.ok()) << restored.status();
  return restored.ok() ? *std::move(restored) : nullptr;
}

class SimulationStateTest : public ::testing::TestWithParam<smoke::v1::Backend> {};

TEST_P(SimulationStateTest, RestoredSimulationStepsOnBitForBit) {
  const smoke::v1::Scenario scenario = TestScenario(GetParam());
  for (const double save_s : {1.2, 3.0}) {
    SCOPED_TRACE(::testing::Message() << "saved at " << save_s << " s");
    absl::StatusOr<std::unique_ptr<Simulation>> original = Simulation::Create(scenario, Options());
    if (absl::IsUnavailable(original.status())) GTEST_SKIP() << original.status();
    ASSERT_THAT(original.status(), IsOk());
    ASSERT_THAT((*original)->RunUntil(save_s), IsOk());
    std::unique_ptr<Simulation> restored = SaveAndRestore(**original, scenario);
    ASSERT_NE(restored, nullptr);
    ExpectSameParticles(**original, *restored, "right after the restore");
    ExpectSameBookkeeping(**original, *restored, "right after the restore");
    // Past every remaining event (the last is at 4.1 s), the prune and interface re-reads.
    for (int step = 1; step <= 40; ++step) {
      ASSERT_THAT((*original)->Step(), IsOk());
      ASSERT_THAT(restored->Step(), IsOk());
      if (step % 20 == 0) {
        const std::string when = absl::StrCat(step, " steps after the restore");
        ExpectSameParticles(**original, *restored, when);
        ExpectSameBookkeeping(**original, *restored, when);
      }
    }
    ASSERT_THAT((*original)->RunUntil(5.0), IsOk());
    ASSERT_THAT(restored->RunUntil(5.0), IsOk());
    ExpectSameParticles(**original, *restored, "at 5 s");
    ExpectSameBookkeeping(**original, *restored, "at 5 s");
    EXPECT_EQ(*(*original)->cells().IsOpen("door"), *restored->cells().IsOpen("door"));
    EXPECT_EQ((*original)->cells().types(), restored->cells().types())
        << "the door's neutral plane differs";
  }
}

TEST_P(SimulationStateTest, FreshSimulationDiffersFromTheRestoredOne) {
  // The comparison above can fail: a simulation that only shares the scenario and the time
  // (not the state) does not match the original.
  const smoke::v1::Scenario scenario = TestScenario(GetParam());
  absl::StatusOr<std::unique_ptr<Simulation>> original = Simulation::Create(scenario, Options());
  if (absl::IsUnavailable(original.status())) GTEST_SKIP() << original.status();
  ASSERT_THAT(original.status(), IsOk());
  ASSERT_THAT((*original)->RunUntil(3.0), IsOk());
  absl::StatusOr<SimulationState> state = (*original)->SaveState();
  ASSERT_THAT(state.status(), IsOk());
  state->solver.moves += 1;  // one kick counter off
  absl::StatusOr<std::unique_ptr<Simulation>> skewed =
      Simulation::Restore(scenario, *state, Options());
  ASSERT_THAT(skewed.status(), IsOk());
  ASSERT_THAT((*original)->Step(), IsOk());
  ASSERT_THAT((*skewed)->Step(), IsOk());
  ParticleSet a;
  ParticleSet b;
  ASSERT_THAT((*original)->solver().ReadParticles(&a), IsOk());
  ASSERT_THAT((*skewed)->solver().ReadParticles(&b), IsOk());
  a = ById(a);
  b = ById(b);
  EXPECT_FALSE(SameBits(a.x, b.x) && SameBits(a.y, b.y) && SameBits(a.z, b.z));
}

INSTANTIATE_TEST_SUITE_P(Persistence, SimulationStateTest,
                         ::testing::Values(smoke::v1::BACKEND_CPU, smoke::v1::BACKEND_REFERENCE,
                                           smoke::v1::BACKEND_GPU),
                         [](const ::testing::TestParamInfo<smoke::v1::Backend>& param) {
                           switch (param.param) {
                             case smoke::v1::BACKEND_CPU:
                               return "cpu";
                             case smoke::v1::BACKEND_REFERENCE:
                               return "reference";
                             default:
                               return "gpu";
                           }
                         });

class PersistenceStateCheckTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = TestScenario(smoke::v1::BACKEND_CPU);
    absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(scenario_);
    ASSERT_THAT(sim.status(), IsOk());
    ASSERT_THAT((*sim)->RunUntil(2.2), IsOk());
    absl::StatusOr<SimulationState> state = (*sim)->SaveState();
    ASSERT_THAT(state.status(), IsOk());
    state_ = *std::move(state);
  }
  absl::Status Restore() const { return Simulation::Restore(scenario_, state_).status(); }

  smoke::v1::Scenario scenario_;
  SimulationState state_;
};

TEST_F(PersistenceStateCheckTest, AcceptsItsOwnSave) { EXPECT_THAT(Restore(), IsOk()); }

TEST_F(PersistenceStateCheckTest, RejectsAnotherScenariosFires) {
  scenario_.mutable_fires(1)->set_name("other");
  EXPECT_THAT(Restore(), StatusIs(absl::StatusCode::kInvalidArgument,
                                  "fires[1].name: saved \"bin\", the scenario has \"other\""));
  state_.fires.pop_back();
  EXPECT_THAT(Restore(), StatusIs(absl::StatusCode::kInvalidArgument, "fires: 1 saved for 2"));
}

TEST_F(PersistenceStateCheckTest, RejectsAPlaybackPositionPastTheEvents) {
  state_.next_event = 9;
  EXPECT_THAT(Restore(), StatusIs(absl::StatusCode::kInvalidArgument,
                                  "next_event: 9 is past the scenario's 8 events"));
}

TEST_F(PersistenceStateCheckTest, RejectsACurveThatDoesNotBuild) {
  ASSERT_TRUE(state_.fires[0].curve.has_value());
  state_.fires[0].curve->events.push_back({false, 0.1, 0.0});  // re-ignite a burning curve
  EXPECT_THAT(Restore(), StatusIs(absl::StatusCode::kInvalidArgument, "fires[0].curve.events["));
}

TEST_F(PersistenceStateCheckTest, RejectsBadEmitterAndLedgerValues) {
  state_.emitter.sources[1].carry = 1.5;
  EXPECT_THAT(Restore(), StatusIs(absl::StatusCode::kInvalidArgument,
                                  "emitter.sources[1].carry: must be in [0, 1), got 1.5"));
  state_.emitter.sources[1].carry = 0.0;
  ASSERT_GE(state_.births.size(), 2u);
  std::swap(state_.births[0], state_.births[1]);
  EXPECT_THAT(Restore(), StatusIs(absl::StatusCode::kInvalidArgument, "births[1]"));
}

TEST_F(PersistenceStateCheckTest, RejectsParticlesOutsideFreeCellsAndOverTheBudget) {
  ASSERT_FALSE(state_.particles.empty());
  state_.particles.y[0] = -5.0f;
  EXPECT_THAT(Restore(), StatusIs(absl::StatusCode::kInvalidArgument, "particles: "));
  scenario_.mutable_settings()->set_particle_budget(10);
  EXPECT_THAT(Restore(), StatusIs(absl::StatusCode::kInvalidArgument,
                                  "exceed the particle budget of 10"));
}

TEST_F(PersistenceStateCheckTest, RejectsNonFiniteValues) {
  state_.fires[0].production.soot_kg_per_s = std::nan("");
  EXPECT_THAT(Restore(), StatusIs(absl::StatusCode::kInvalidArgument,
                                  "fires[0].production.soot_kg_per_s: must be finite"));
  state_.fires[0].production.soot_kg_per_s = 0.0;
  state_.openings[0].neutral_plane_m = std::numeric_limits<double>::infinity();
  EXPECT_THAT(Restore(), StatusIs(absl::StatusCode::kInvalidArgument,
                                  "openings[0].neutral_plane_m"));
}

TEST(PersistenceStateProtoTest, RejectsArraysOfDifferentLengthsAndTooManyParticles) {
  smoke::v1::SavedSimulation proto;
  for (int i = 0; i < 5; ++i) {
    proto.mutable_particles()->add_x_m(1.0f);
    proto.mutable_particles()->add_y_m(1.0f);
    proto.mutable_particles()->add_z_m(1.0f);
    proto.mutable_particles()->add_heat(1.0f);
    proto.mutable_particles()->add_id(static_cast<uint32_t>(i));
  }
  EXPECT_THAT(StateFromProto(proto, 5).status(), IsOk());
  EXPECT_THAT(StateFromProto(proto, 4).status(),
              StatusIs(absl::StatusCode::kInvalidArgument, "particles: 5 exceed the limit of 4"));
  proto.mutable_particles()->add_heat(1.0f);
  EXPECT_THAT(StateFromProto(proto, 10).status(),
              StatusIs(absl::StatusCode::kInvalidArgument, "heat 6"));
}

TEST(PersistenceStateProtoTest, RejectsMoreLedgerEntriesThanBirths) {
  smoke::v1::SavedSimulation proto;
  proto.set_emitted(1);
  for (int i = 0; i < 2; ++i) {
    proto.add_birth_first_serial(i);
    proto.add_birth_count(1);
    proto.add_birth_rise_k(1.0f);
  }
  EXPECT_THAT(StateFromProto(proto, 10).status(),
              StatusIs(absl::StatusCode::kInvalidArgument, "births: 2 entries for 1 particles"));
}

TEST(PersistenceRoomObserverTest, DetectorLatchesRoundTrip) {
  const smoke::v1::Scenario scenario = TestScenario(smoke::v1::BACKEND_CPU);
  absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(scenario);
  ASSERT_THAT(sim.status(), IsOk());
  RoomObserver observer(scenario.probes(), (*sim)->cells());
  EXPECT_THAT(observer.RestoreDetectorActivations({2.5}), IsOk());
  EXPECT_EQ(observer.detector_activations(), std::vector<std::optional<double>>{2.5});
  absl::StatusOr<RoomObservation> seen = observer.Observe(**sim);
  ASSERT_THAT(seen.status(), IsOk());
  EXPECT_EQ(seen->probes[0].detector_activated_s, 2.5);
  EXPECT_THAT(observer.RestoreDetectorActivations({}),
              StatusIs(absl::StatusCode::kInvalidArgument, "0 detector states for 1 probes"));
  EXPECT_THAT(observer.RestoreDetectorActivations({-1.0}),
              StatusIs(absl::StatusCode::kInvalidArgument, "probes[0].detector_activated_s"));
}

}  // namespace
}  // namespace smoke::sim
