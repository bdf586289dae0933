// smoke-server with a state directory, in process (server/service/state_saver.h): rooms come back
// after a graceful shutdown as they were, deleted rooms leave no file, and a state that does not
// fit its scenario is moved aside instead of crashing the start.
#include "server/service/state_saver.h"

#include <unistd.h>

#include <cmath>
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

using ::smoke::testing::Context;
using ::smoke::testing::CreateRoom;
using ::smoke::testing::IsOk;
using ::smoke::testing::SmallScenario;
using ::smoke::testing::TempDir;
using ::smoke::testing::TestServer;

SmokeServerOptions Options(const std::string& state_dir) {
  SmokeServerOptions options;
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

TEST(PersistenceServerTest, RoomComesBackAfterAGracefulShutdown) {
  TempDir dir;
  smoke::v1::RoomStatus before;
  {
    TestServer server(Options(dir.path()));
    auto stub = server.Stub();
    CreateRoom(*stub, "kept", SmallScenario(), /*time_scale=*/4.0);
    CreateRoom(*stub, "still", SmallScenario(), 1.0, /*paused=*/true);
    ASSERT_TRUE(WaitFor([&] { return Status(*stub, "kept").sim_time_s() >= 2.0; }));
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
    server.Shutdown();  // saves every room a last time, after the last step
  }
  absl::StatusOr<std::unique_ptr<StateStore>> store = StateStore::Open(dir.path());
  ASSERT_THAT(store.status(), IsOk());
  absl::StatusOr<smoke::v1::RoomStateFile> saved = (*store)->Load((*store)->PathOf("kept"));
  ASSERT_THAT(saved.status(), IsOk());
  const uint64_t saved_step = saved->simulation().step();
  EXPECT_GE(saved_step, before.tick());
  const absl::Time restart = absl::Now();
  TestServer again(Options(dir.path()));
  auto stub = again.Stub();
  smoke::v1::ListRoomsResponse list;
  ASSERT_TRUE(stub->ListRooms(Context().get(), smoke::v1::ListRoomsRequest(), &list).ok());
  ASSERT_EQ(list.rooms_size(), 2);
  const smoke::v1::RoomStatus after = Status(*stub, "kept");
  // From the instant of the final save on (it ran after the last step), and no further than
  // the restored room can have stepped since the restart began: time scale x wall time / dt,
  // plus one tick's catch-up. The bound follows the wall clock, so a slow (sanitized) build
  // that takes longer to get here still checks that the room resumed from the saved step.
  const double wall_s = absl::ToDoubleSeconds(absl::Now() - restart);
  const double step_s = SmallScenario().settings().dt_s();
  ASSERT_GT(step_s, 0.0);
  const uint64_t steps_since_restart =
      static_cast<uint64_t>(std::ceil(after.time_scale() * wall_s / step_s)) +
      Room::kMaxStepsPerTick;
  EXPECT_GE(after.tick(), saved_step);
  EXPECT_LE(after.tick(), saved_step + steps_since_restart) << "wall " << wall_s << " s";
  EXPECT_EQ(after.time_scale(), 4.0);
  EXPECT_FALSE(after.paused());
  EXPECT_GE(after.particles().emitted(), before.particles().emitted());
  ASSERT_NE(Fire(after, "f2"), nullptr);
  EXPECT_TRUE(Fire(after, "f2")->burning());
  ASSERT_EQ(after.openings_size(), 1);
  EXPECT_TRUE(after.openings(0).open());
  ASSERT_TRUE(WaitFor([&] { return Status(*stub, "kept").sim_time_s() > after.sim_time_s(); }))
      << "the restored room does not step";
  const smoke::v1::RoomStatus still = Status(*stub, "still");
  EXPECT_TRUE(still.paused());
  EXPECT_EQ(still.sim_time_s(), 0.0);
}

TEST(PersistenceServerTest, DeletedRoomLeavesNoFile) {
  TempDir dir;
  TestServer server(Options(dir.path()));
  auto stub = server.Stub();
  CreateRoom(*stub, "gone", SmallScenario());
  const std::string path = dir.path() + "/room-gone.smokestate";
  ASSERT_TRUE(WaitFor([&] { return Exists(path); })) << "no periodic save";
  smoke::v1::DeleteRoomRequest del;
  del.set_room_id("gone");
  smoke::v1::DeleteRoomResponse deleted;
  ASSERT_TRUE(stub->DeleteRoom(Context().get(), del, &deleted).ok());
  EXPECT_FALSE(Exists(path));
  absl::SleepFor(absl::Milliseconds(600));  // three save periods
  EXPECT_FALSE(Exists(path));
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
