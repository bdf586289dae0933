// Room lifecycle over a real loopback channel: create, get, list, controls, reset, delete.
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/server/test_server.h"

namespace smoke::testing {
namespace {

using ::testing::ElementsAre;

TEST(RoomLifecycleTest, CreateGetListDelete) {
  TestServer server;
  auto stub = server.Stub();
  const smoke::v1::RoomInfo info = CreateRoom(*stub, "r1", SmallScenario());
  EXPECT_EQ(info.room_id(), "r1");
  EXPECT_EQ(info.scenario_name(), "small");
  EXPECT_EQ(info.nx(), 8u);
  EXPECT_EQ(info.ny(), 8u);
  EXPECT_EQ(info.nz(), 8u);
  EXPECT_EQ(info.backend(), "cpu");
  EXPECT_THAT(info.fires(), ElementsAre("f1", "f2"));
  EXPECT_THAT(info.openings(), ElementsAre("door"));
  EXPECT_THAT(info.probes(), ElementsAre("p1"));
  CreateRoom(*stub, "r0", SmallScenario());

  smoke::v1::GetRoomRequest get;
  get.set_room_id("r1");
  smoke::v1::RoomInfo got;
  ASSERT_TRUE(stub->GetRoom(Context(kObserverToken).get(), get, &got).ok());
  EXPECT_EQ(got.room_id(), "r1");

  smoke::v1::ListRoomsResponse list;
  ASSERT_TRUE(stub->ListRooms(Context(kObserverToken).get(), {}, &list).ok());
  ASSERT_EQ(list.rooms_size(), 2);
  EXPECT_EQ(list.rooms(0).room_id(), "r0");
  EXPECT_EQ(list.rooms(1).room_id(), "r1");

  smoke::v1::DeleteRoomRequest del;
  del.set_room_id("r1");
  smoke::v1::DeleteRoomResponse deleted;
  ASSERT_TRUE(stub->DeleteRoom(Context().get(), del, &deleted).ok());
  EXPECT_EQ(stub->GetRoom(Context().get(), get, &got).error_code(), grpc::StatusCode::NOT_FOUND);
  ASSERT_TRUE(stub->ListRooms(Context().get(), {}, &list).ok());
  EXPECT_EQ(list.rooms_size(), 1);
}

// SmallScenario as two spaces on its 8 x 8 x 8 grid of 0.25 m cells: "west" x 0-1 and "east"
// x 1.25-2, the cell column between them wall; the fires in the west, the probes at x
// `probe_x_m`.
smoke::v1::Scenario TwoSpaceScenario(double probe_x_m) {
  smoke::v1::Scenario scenario = SmallScenario();
  AddSpanSpace(scenario.mutable_room(), "west", 0.0, 1.0);
  AddSpanSpace(scenario.mutable_room(), "east", 1.25, 2.0);
  for (smoke::v1::Fire& fire : *scenario.mutable_fires()) fire.mutable_position_m()->set_x(0.5);
  for (smoke::v1::Probe& probe : *scenario.mutable_probes()) {
    probe.mutable_position_m()->set_x(probe_x_m);
  }
  return scenario;
}

TEST(RoomLifecycleTest, ABuildingReturnsItsGeometryAndReadingsPerSpace) {
  TestServer server;
  auto stub = server.Stub();
  // The two spaces with an internal door through the wall between them.
  smoke::v1::Scenario scenario = TwoSpaceScenario(1.6);
  smoke::v1::Room* room = scenario.mutable_room();
  smoke::v1::Opening* door = room->add_openings();
  door->set_name("inner");
  door->set_kind(smoke::v1::OPENING_KIND_DOOR);
  door->set_open(true);
  door->mutable_box_m()->mutable_min_m()->set_x(1.0);
  door->mutable_box_m()->mutable_min_m()->set_z(0.5);
  door->mutable_box_m()->mutable_max_m()->set_x(1.25);
  door->mutable_box_m()->mutable_max_m()->set_y(1.5);
  door->mutable_box_m()->mutable_max_m()->set_z(1.0);
  const smoke::v1::RoomInfo info = CreateRoom(*stub, "b", scenario);
  EXPECT_EQ(info.warnings_size(), 0);  // the door joins the fire's space to the other
  const smoke::v1::RoomGeometry& g = info.geometry();
  ASSERT_EQ(g.spaces_size(), 2);
  EXPECT_EQ(g.spaces(1).name(), "east");
  EXPECT_DOUBLE_EQ(g.spaces(1).box_m().min_m().x(), 1.25);
  ASSERT_EQ(g.openings_size(), 2);
  const smoke::v1::RoomGeometry::Opening& inner = g.openings(1);
  EXPECT_TRUE(inner.internal());
  EXPECT_EQ(inner.space_a() + inner.space_b(), "westeast");
  EXPECT_DOUBLE_EQ(inner.box_m().min_m().x(), 1.0);
  EXPECT_DOUBLE_EQ(inner.box_m().max_m().x(), 1.25);
  EXPECT_DOUBLE_EQ(inner.box_m().max_m().y(), 1.5);
  EXPECT_DOUBLE_EQ(inner.box_m().min_m().z(), 0.5);
  EXPECT_DOUBLE_EQ(inner.box_m().max_m().z(), 1.0);
  EXPECT_FALSE(g.openings(0).internal());
  EXPECT_EQ(g.openings(0).space_a(), "east");
  EXPECT_EQ(g.openings(0).space_b(), "");
  EXPECT_DOUBLE_EQ(g.openings(0).box_m().min_m().x(), 2.0);  // the wall layer outside x = 2
  EXPECT_EQ(g.fires_size(), scenario.fires_size());
  EXPECT_EQ(g.probes_size(), scenario.probes_size());
  ASSERT_EQ(info.status().spaces_size(), 2);
  EXPECT_EQ(info.status().spaces(0).name(), "west");
  // The smoke through each opening, both ways (none yet at t = 0).
  ASSERT_EQ(info.status().openings_size(), 2);
  EXPECT_EQ(info.status().openings(1).name(), "inner");
  EXPECT_EQ(info.status().openings(1).smoke_out_kg_per_s(), 0.0);
  EXPECT_EQ(info.status().openings(1).smoke_in_kg_per_s(), 0.0);
}

TEST(RoomLifecycleTest, CreateAndGetRoomCarryTheValidatorsWarnings) {
  // Two spaces with a wall column between them and no door: the fire's smoke cannot reach the
  // east one. The room is created, and CreateRoom and GetRoom say so with the field path.
  TestServer server;
  auto stub = server.Stub();
  smoke::v1::Scenario scenario = TwoSpaceScenario(0.5);
  scenario.mutable_room()->clear_openings();
  const smoke::v1::RoomInfo info = CreateRoom(*stub, "walled", scenario);
  ASSERT_EQ(info.warnings_size(), 1);
  EXPECT_EQ(info.warnings(0).rfind("room.spaces[1]", 0), 0u) << info.warnings(0);
  smoke::v1::GetRoomRequest get;
  get.set_room_id("walled");
  smoke::v1::RoomInfo got;
  ASSERT_TRUE(stub->GetRoom(Context().get(), get, &got).ok());
  ASSERT_EQ(got.warnings_size(), 1);
  EXPECT_EQ(got.warnings(0), info.warnings(0));
}

TEST(RoomLifecycleTest, AOneSpaceRoomIsOneSpaceNamedAfterIt) {
  TestServer server;
  auto stub = server.Stub();
  const smoke::v1::RoomInfo info = CreateRoom(*stub, "r", SmallScenario());
  ASSERT_EQ(info.geometry().spaces_size(), 1);
  EXPECT_DOUBLE_EQ(info.geometry().spaces(0).box_m().max_m().x(), info.nx() * info.cell_size_m());
  ASSERT_EQ(info.status().spaces_size(), 1);
  EXPECT_EQ(info.status().spaces(0).name(), info.geometry().spaces(0).name());
}

TEST(RoomLifecycleTest, CreateFromRoomAlone) {
  TestServer server;
  auto stub = server.Stub();
  smoke::v1::CreateRoomRequest request;
  request.set_room_id("bare");
  *request.mutable_room() = SmallScenario().room();
  smoke::v1::RoomInfo info;
  ASSERT_TRUE(stub->CreateRoom(Context().get(), request, &info).ok());
  EXPECT_EQ(info.fires_size(), 0);
  EXPECT_EQ(info.particle_budget(), 200000);  // the server's per-room limit when unset
}

// On a fake clock: the room makes exactly one 0.05 s step per 0.05 s / time_scale of clock
// time, none while paused (paused time is not caught up on resume), and a new time scale holds
// from its change on.
TEST(RoomLifecycleTest, StepsAtScaledRealTimeAndPauses) {
  FakeClock clock;
  TestServerOptions options;
  options.clock = &clock;
  TestServer server(options);
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), /*time_scale=*/10.0);
  // 0.3 s of clock time at 10x is 3 s simulated: 60 steps of 0.05 s, 5 ms each.
  smoke::v1::RoomStatus status = AdvanceRoomSteps(clock, *stub, "r", 60, absl::Milliseconds(5));
  EXPECT_EQ(status.tick(), 60u);
  EXPECT_NEAR(status.sim_time_s(), 3.0, 1e-9);
  EXPECT_GT(status.particles().alive(), 0);
  EXPECT_EQ(status.lag_s(), 0.0) << "every step ran when due";

  smoke::v1::PauseRoomRequest pause;
  pause.set_room_id("r");
  ASSERT_TRUE(stub->PauseRoom(Context().get(), pause, &status).ok());
  EXPECT_TRUE(status.paused());
  const double paused_at = status.sim_time_s();
  const uint64_t paused_tick = status.tick();
  clock.Advance(absl::Milliseconds(200));
  EXPECT_EQ(RoomStatusOf(*stub, "r").sim_time_s(), paused_at);

  smoke::v1::SetTimeScaleRequest scale;
  scale.set_room_id("r");
  scale.set_time_scale(20.0);
  ASSERT_TRUE(stub->SetTimeScale(Context().get(), scale, &status).ok());
  EXPECT_EQ(status.time_scale(), 20.0);
  EXPECT_EQ(status.sim_time_s(), paused_at);  // still paused

  smoke::v1::ResumeRoomRequest resume;
  resume.set_room_id("r");
  ASSERT_TRUE(stub->ResumeRoom(Context().get(), resume, &status).ok());
  // 0.1 s at 20x: 2 s simulated, 40 steps of 2.5 ms; the 200 ms paused are not caught up.
  status = AdvanceRoomSteps(clock, *stub, "r", 40, absl::Microseconds(2500));
  EXPECT_EQ(status.tick(), paused_tick + 40);
  EXPECT_NEAR(status.sim_time_s(), paused_at + 2.0, 1e-9);

  smoke::v1::ResetRoomRequest reset;
  reset.set_room_id("r");
  ASSERT_TRUE(stub->PauseRoom(Context().get(), pause, &status).ok());
  ASSERT_TRUE(stub->ResetRoom(Context().get(), reset, &status).ok());
  EXPECT_EQ(status.tick(), 0u);
  EXPECT_EQ(status.particles().alive(), 0);
  EXPECT_TRUE(status.paused());
}

// The step cost is what a step takes on the server's clock, here the real one.
TEST(RoomLifecycleTest, ReportsStepCostOnTheRealClock) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), /*time_scale=*/10.0);
  smoke::v1::RoomStatus status = RoomStatusOf(*stub, "r");
  for (int i = 0; i < 20000 && status.tick() == 0; ++i) {
    absl::SleepFor(absl::Milliseconds(1));
    status = RoomStatusOf(*stub, "r");
  }
  ASSERT_GT(status.tick(), 0u);
  EXPECT_GT(status.step_cost_ms(), 0.0);
}

TEST(RoomLifecycleTest, FireAndOpeningControlsShowInStatus) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), 1.0, /*paused=*/true);
  smoke::v1::IgniteFireRequest ignite;
  ignite.set_room_id("r");
  ignite.set_fire("f2");
  smoke::v1::RoomStatus status;
  ASSERT_TRUE(stub->IgniteFire(Context().get(), ignite, &status).ok());
  ASSERT_EQ(status.fires_size(), 2);
  EXPECT_TRUE(status.fires(1).burning());

  smoke::v1::ChangeFireRequest change;
  change.set_room_id("r");
  change.set_fire("f1");
  change.set_emission_particles_per_s(123.0);
  ASSERT_TRUE(stub->ChangeFire(Context().get(), change, &status).ok());
  EXPECT_EQ(status.fires(0).emission_particles_per_s(), 123.0);

  smoke::v1::ExtinguishFireRequest out;
  out.set_room_id("r");
  out.set_fire("f1");
  ASSERT_TRUE(stub->ExtinguishFire(Context().get(), out, &status).ok());
  EXPECT_FALSE(status.fires(0).burning());

  smoke::v1::SetOpeningRequest open;
  open.set_room_id("r");
  open.set_opening("door");
  open.set_open(true);
  ASSERT_TRUE(stub->SetOpening(Context().get(), open, &status).ok());
  ASSERT_EQ(status.openings_size(), 1);
  EXPECT_TRUE(status.openings(0).open());
}

TEST(RoomLifecycleTest, PhysicalFireReportsHrrAndTakesHrrChanges) {
  FakeClock clock;
  TestServerOptions options;
  options.clock = &clock;
  TestServer server(options);
  auto stub = server.Stub();
  smoke::v1::Scenario scenario = SmallScenario();
  scenario.clear_events();
  smoke::v1::Fire* fire = scenario.mutable_fires(0);
  fire->set_emission_particles_per_s(0);
  fire->mutable_hrr()->mutable_steady()->set_hrr_kw(50.0);
  CreateRoom(*stub, "r", scenario, 10.0);
  smoke::v1::RoomStatus status = AdvanceRoomSteps(clock, *stub, "r", 60, absl::Milliseconds(5));
  EXPECT_NEAR(status.fires(0).hrr_kw(), 50.0, 1e-9);
  EXPECT_GT(status.particles().alive(), 0);
  ASSERT_EQ(status.probes_size(), 1);
  EXPECT_GT(status.probes(0).values_size(), 0) << "temperature and detector readings";

  smoke::v1::ChangeFireRequest change;
  change.set_room_id("r");
  change.set_fire("f1");
  change.set_hrr_kw(80.0);
  ASSERT_TRUE(stub->ChangeFire(Context().get(), change, &status).ok());
  status = AdvanceRoomSteps(clock, *stub, "r", 1, absl::Milliseconds(5));
  EXPECT_NEAR(status.fires(0).hrr_kw(), 80.0, 1e-9);

  // A particle rate does not fit a fire with an HRR curve.
  change.clear_hrr_kw();
  change.set_emission_particles_per_s(100.0);
  EXPECT_EQ(stub->ChangeFire(Context().get(), change, &status).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
}

TEST(RoomLifecycleTest, RoomLimitIsResourceExhausted) {
  TestServerOptions options;
  options.max_rooms = 2;
  TestServer server(options);
  auto stub = server.Stub();
  CreateRoom(*stub, "a", SmallScenario(), 1.0, true);
  CreateRoom(*stub, "b", SmallScenario(), 1.0, true);
  smoke::v1::CreateRoomRequest request;
  request.set_room_id("c");
  *request.mutable_scenario() = SmallScenario();
  smoke::v1::RoomInfo info;
  const grpc::Status status = stub->CreateRoom(Context().get(), request, &info);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), ::testing::HasSubstr("--max_rooms"));
}

}  // namespace
}  // namespace smoke::testing
