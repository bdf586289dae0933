// Bearer tokens and roles, checked on every call.
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/service/token_store.h"
#include "tests/support/status_matchers.h"
#include "tests/server/test_server.h"

namespace smoke::testing {
namespace {

using service::Role;
using service::TokenStore;

TEST(AuthTest, MissingOrUnknownTokenIsUnauthenticated) {
  TestServer server;
  auto stub = server.Stub();
  smoke::v1::ListRoomsResponse list;
  grpc::Status status = stub->ListRooms(Context("").get(), {}, &list);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_THAT(status.error_message(), ::testing::HasSubstr("authorization"));
  status = stub->ListRooms(Context("not-a-known-token-at-all").get(), {}, &list);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_THAT(status.error_message(), ::testing::HasSubstr("unknown bearer token"));

  grpc::ClientContext context;
  context.AddMetadata("authorization", std::string("Basic ") + kInstructorToken);
  status = stub->ListRooms(&context, {}, &list);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED);

  // Subscribe is checked too.
  grpc::ClientContext sub_context;
  auto reader = stub->Subscribe(&sub_context, SubscribeRequest("r", {smoke::v1::CHANNEL_GRID}));
  smoke::v1::SubscribeResponse response;
  EXPECT_FALSE(reader->Read(&response));
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED);
}

TEST(AuthTest, ObserverMayListAndSubscribeButNotChangeRooms) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), 10.0);

  smoke::v1::CreateRoomRequest create;
  create.set_room_id("r2");
  *create.mutable_scenario() = SmallScenario();
  smoke::v1::RoomInfo info;
  grpc::Status status = stub->CreateRoom(Context(kObserverToken).get(), create, &info);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_THAT(status.error_message(), ::testing::HasSubstr("needs instructor"));

  smoke::v1::IgniteFireRequest ignite;
  ignite.set_room_id("r");
  ignite.set_fire("f2");
  smoke::v1::RoomStatus room_status;
  EXPECT_EQ(stub->IgniteFire(Context(kObserverToken).get(), ignite, &room_status).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  smoke::v1::DeleteRoomRequest del;
  del.set_room_id("r");
  smoke::v1::DeleteRoomResponse deleted;
  EXPECT_EQ(stub->DeleteRoom(Context(kObserverToken).get(), del, &deleted).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  smoke::v1::PauseRoomRequest pause;
  pause.set_room_id("r");
  EXPECT_EQ(stub->PauseRoom(Context(kObserverToken).get(), pause, &room_status).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);

  smoke::v1::ListRoomsResponse list;
  EXPECT_TRUE(stub->ListRooms(Context(kObserverToken).get(), {}, &list).ok());
  EXPECT_EQ(list.rooms_size(), 1);
  smoke::v1::GetRoomStatusRequest get;
  get.set_room_id("r");
  ASSERT_TRUE(stub->GetRoomStatus(Context(kObserverToken).get(), get, &room_status).ok());
  EXPECT_FALSE(room_status.fires(1).burning()) << "the denied ignite changed nothing";

  Subscriber sub(*stub, SubscribeRequest("r", {smoke::v1::CHANNEL_METRICS}, 20.0), kObserverToken);
  EXPECT_TRUE(sub.WaitForFrames(2));
}

TEST(TokenStoreTest, ParsesRolesAndRejectsBadLines) {
  absl::StatusOr<TokenStore> store = TokenStore::Parse(
      "# comment\n\naaaaaaaaaaaaaaaa instructor alice\nbbbbbbbbbbbbbbbb observer\n", "tokens");
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_EQ(store->size(), 2u);
  EXPECT_THAT(store->Authorize("Bearer aaaaaaaaaaaaaaaa", Role::kInstructor), IsOk());
  EXPECT_THAT(store->Authorize("Bearer bbbbbbbbbbbbbbbb", Role::kObserver), IsOk());
  EXPECT_THAT(store->Authorize("Bearer bbbbbbbbbbbbbbbb", Role::kInstructor),
              StatusIs(absl::StatusCode::kPermissionDenied, "needs instructor"));
  EXPECT_THAT(store->Authorize(std::nullopt, Role::kObserver),
              StatusIs(absl::StatusCode::kUnauthenticated, "missing"));

  EXPECT_THAT(TokenStore::Parse("short instructor\n", "t"),
              StatusIs(absl::StatusCode::kInvalidArgument, "t:1: token shorter"));
  EXPECT_THAT(TokenStore::Parse("aaaaaaaaaaaaaaaa admin\n", "t"),
              StatusIs(absl::StatusCode::kInvalidArgument, "t:1: role must be"));
  EXPECT_THAT(TokenStore::Parse("aaaaaaaaaaaaaaaa observer\naaaaaaaaaaaaaaaa observer\n", "t"),
              StatusIs(absl::StatusCode::kInvalidArgument, "t:2: token repeated"));
  EXPECT_THAT(TokenStore::Parse("aaaaaaaaaaaaaaaa\n", "t"),
              StatusIs(absl::StatusCode::kInvalidArgument, "t:1: expected"));
  EXPECT_THAT(TokenStore::LoadFile("/nonexistent/tokens"),
              StatusIs(absl::StatusCode::kNotFound, "/nonexistent/tokens"));
}

}  // namespace
}  // namespace smoke::testing
