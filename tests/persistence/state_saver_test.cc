// smoke-server with a state directory, in process (server/service/state_saver.h): rooms come back
// after a graceful shutdown as they were, deleted rooms leave no file, and a state that does not
// fit its scenario is moved aside instead of crashing the start.
#include "server/service/state_saver.h"

#include <unistd.h>

#include <memory>
#include <string>

#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/service/room.h"
#include "server/service/smoke_server.h"
#include "server/service/state_store.h"
#include "tests/server/test_server.h"
#include "tests/support/status_matchers.h"

namespace smoke::service {
namespace {

using ::smoke::testing::AdvanceRoomSteps;
using ::smoke::testing::Context;
using ::smoke::testing::CreateRoom;
using ::smoke::testing::FakeClock;
using ::smoke::testing::IsOk;
using ::smoke::testing::SmallScenario;
using ::smoke::testing::TempDir;
using ::smoke::testing::TestServer;

SmokeServerOptions Options(const std::string& state_dir, Clock* clock = RealClock()) {
  SmokeServerOptions options;
  options.clock = clock;
  options.listen_address = "127.0.0.1:0";
  options.insecure = true;
  options.sim.default_backend = smoke::v1::BACKEND_CPU;
  options.limits.max_particles_per_room = 200000;
  options.limits.max_time_scale = 50.0;
  options.shutdown_grace = absl::Seconds(1);
  options.state_dir = state_dir;
  options.state_save_interval = absl::Milliseconds(200);
  return options;
}

smoke::v1::RoomStatus Status(smoke::v1::SmokeService::Stub& stub, const std::string& id) {
  smoke::v1::GetRoomStatusRequest request;
  request.set_room_id(id);
  smoke::v1::RoomStatus status;
  const grpc::Status rpc = stub.GetRoomStatus(Context().get(), request, &status);
  EXPECT_TRUE(rpc.ok()) << rpc.error_message();
  return status;
}

bool WaitFor(const std::function<bool()>& done, absl::Duration timeout = absl::Seconds(20)) {
  const absl::Time deadline = absl::Now() + timeout;
  while (!done()) {
    if (absl::Now() > deadline) return false;
    absl::SleepFor(absl::Milliseconds(20));
  }
  return true;
}

bool Exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

const smoke::v1::FireReading* Fire(const smoke::v1::RoomStatus& status, const std::string& name) {
  for (const smoke::v1::FireReading& fire : status.fires()) {
    if (fire.name() == name) return &fire;
  }
  return nullptr;
}

// On a fake clock: the rooms step only when the test moves time, so the restored room must be
// exactly at the saved step, and step on from there.
TEST(PersistenceServerTest, RoomComesBackAfterAGracefulShutdown) {
  TempDir dir;
  FakeClock clock;
  smoke::v1::RoomStatus before;
  {
    TestServer server(Options(dir.path(), &clock));
    auto stub = server.Stub();
    CreateRoom(*stub, "kept", SmallScenario(), /*time_scale=*/4.0);
    CreateRoom(*stub, "still", SmallScenario(), 1.0, /*paused=*/true);
    // 2 simulated seconds at 4x: 40 steps of 12.5 ms.
    AdvanceRoomSteps(clock, *stub, "kept", 40, absl::Microseconds(12500));
    smoke::v1::IgniteFireRequest ignite;
    ignite.set_room_id("kept");
    ignite.set_fire("f2");
    smoke::v1::RoomStatus ignored;
    ASSERT_TRUE(stub->IgniteFire(Context().get(), ignite, &ignored).ok());
    smoke::v1::SetOpeningRequest open;
    open.set_room_id("kept");
    open.set_opening("door");
    open.set_open(true);
    ASSERT_TRUE(stub->SetOpening(Context().get(), open, &ignored).ok());
    before = Status(*stub, "kept");
    EXPECT_EQ(before.tick(), 40u);
    server.Shutdown();  // saves every room a last time, after the last step
  }
  absl::StatusOr<std::unique_ptr<StateStore>> store = StateStore::Open(dir.path());
  ASSERT_THAT(store.status(), IsOk());
  absl::StatusOr<smoke::v1::RoomStateFile> saved = (*store)->Load((*store)->PathOf("kept"));
  ASSERT_THAT(saved.status(), IsOk());
  const uint64_t saved_step = saved->simulation().step();
  EXPECT_EQ(saved_step, before.tick());
  TestServer again(Options(dir.path(), &clock));
  auto stub = again.Stub();
  smoke::v1::ListRoomsResponse list;
  ASSERT_TRUE(stub->ListRooms(Context().get(), smoke::v1::ListRoomsRequest(), &list).ok());
  ASSERT_EQ(list.rooms_size(), 2);
  const smoke::v1::RoomStatus after = Status(*stub, "kept");
  EXPECT_EQ(after.tick(), saved_step) << "no clock time has passed since the restart";
  EXPECT_EQ(after.time_scale(), 4.0);
  EXPECT_FALSE(after.paused());
  EXPECT_EQ(after.particles().emitted(), before.particles().emitted());
  ASSERT_NE(Fire(after, "f2"), nullptr);
  EXPECT_TRUE(Fire(after, "f2")->burning());
  ASSERT_EQ(after.openings_size(), 1);
  EXPECT_TRUE(after.openings(0).open());
  const smoke::v1::RoomStatus stepped =
      AdvanceRoomSteps(clock, *stub, "kept", 1, absl::Microseconds(12500));
  EXPECT_EQ(stepped.tick(), saved_step + 1) << "the restored room steps on";
  const smoke::v1::RoomStatus still = Status(*stub, "still");
  EXPECT_TRUE(still.paused());
  EXPECT_EQ(still.sim_time_s(), 0.0);
}

// On a fake clock: after the delete, save periods pass (a witness room's file, removed by hand,
// comes back) and the deleted room's file does not.
TEST(PersistenceServerTest, DeletedRoomLeavesNoFile) {
  TempDir dir;
  FakeClock clock;
  TestServer server(Options(dir.path(), &clock));
  auto stub = server.Stub();
  CreateRoom(*stub, "gone", SmallScenario(), 1.0, /*paused=*/true);
  CreateRoom(*stub, "witness", SmallScenario(), 1.0, /*paused=*/true);
  const std::string path = dir.path() + "/room-gone.smokestate";
  const std::string witness = dir.path() + "/room-witness.smokestate";
  // The saver and both scheduler threads wait on the clock: the saver's period has begun.
  constexpr int kClockUsers = 3;
  ASSERT_TRUE(clock.AwaitWaiters(kClockUsers));
  clock.Advance(absl::Milliseconds(200));  // one save period
  ASSERT_TRUE(WaitFor([&] { return Exists(path) && Exists(witness); })) << "no periodic save";
  smoke::v1::DeleteRoomRequest del;
  del.set_room_id("gone");
  smoke::v1::DeleteRoomResponse deleted;
  ASSERT_TRUE(stub->DeleteRoom(Context().get(), del, &deleted).ok());
  EXPECT_FALSE(Exists(path));
  for (int period = 0; period < 3; ++period) {
    ASSERT_TRUE(clock.AwaitWaiters(kClockUsers));  // the last save is over
    ASSERT_EQ(::unlink(witness.c_str()), 0);
    clock.Advance(absl::Milliseconds(200));
    ASSERT_TRUE(WaitFor([&] { return Exists(witness); })) << "no save in period " << period;
    EXPECT_FALSE(Exists(path));
  }
  server.Shutdown();
  EXPECT_FALSE(Exists(path));
}

TEST(PersistenceServerTest, StateThatDoesNotFitItsScenarioIsMovedAside) {
  TempDir dir;
  {
    TestServer server(Options(dir.path()));
    CreateRoom(*server.Stub(), "bent", SmallScenario());
    CreateRoom(*server.Stub(), "fine", SmallScenario());
  }
  // A well-formed file whose simulation has a fire too few: the checksum is right, the content
  // is not.
  absl::StatusOr<std::unique_ptr<StateStore>> store = StateStore::Open(dir.path());
  ASSERT_THAT(store.status(), IsOk());
  const std::string path = (*store)->PathOf("bent");
  absl::StatusOr<smoke::v1::RoomStateFile> saved = (*store)->Load(path);
  ASSERT_THAT(saved.status(), IsOk());
  saved->mutable_simulation()->mutable_fires()->RemoveLast();
  ASSERT_THAT((*store)->Save(*saved), IsOk());

  TestServer again(Options(dir.path()));
  auto stub = again.Stub();
  smoke::v1::ListRoomsResponse list;
  ASSERT_TRUE(stub->ListRooms(Context().get(), smoke::v1::ListRoomsRequest(), &list).ok());
  ASSERT_EQ(list.rooms_size(), 1);
  EXPECT_EQ(list.rooms(0).room_id(), "fine");
  EXPECT_TRUE(Exists(path + ".corrupt"));
  EXPECT_FALSE(Exists(path));
}

}  // namespace
}  // namespace smoke::service
