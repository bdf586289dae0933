// A table of bad requests, each with the status it must get. After the whole table the room
// the requests aimed at is unchanged and the server still answers.
#include <cmath>
#include <functional>
#include <limits>
#include <ostream>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/server/test_server.h"

namespace smoke::testing {
namespace {

using Stub = smoke::v1::SmokeService::Stub;
using smoke::v1::CHANNEL_GRID;
using smoke::v1::CHANNEL_METRICS;

struct BadRequest {
  std::string name;
  std::function<grpc::Status(Stub&)> call;
  grpc::StatusCode code;
  std::string message;  // a substring of the error message: the field at fault
};

// gtest prints the row by its name.
void PrintTo(const BadRequest& row, std::ostream* os) { *os << row.name; }

grpc::Status Create(Stub& stub, const std::function<void(smoke::v1::CreateRoomRequest*)>& edit) {
  smoke::v1::CreateRoomRequest request;
  request.set_room_id("new");
  *request.mutable_scenario() = SmallScenario();
  edit(&request);
  smoke::v1::RoomInfo info;
  return stub.CreateRoom(Context().get(), request, &info);
}

template <typename Request>
grpc::Status Control(grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&,
                                                  smoke::v1::RoomStatus*),
                     Stub& stub, const std::function<void(Request*)>& edit) {
  Request request;
  request.set_room_id("r");
  edit(&request);
  smoke::v1::RoomStatus status;
  return (stub.*method)(Context().get(), request, &status);
}

grpc::Status Subscribe(Stub& stub, const std::function<void(smoke::v1::SubscribeRequest*)>& edit) {
  smoke::v1::SubscribeRequest request = SubscribeRequest("r", {CHANNEL_GRID});
  edit(&request);
  grpc::ClientContext context;
  context.AddMetadata("authorization", std::string("Bearer ") + kObserverToken);
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  auto reader = stub.Subscribe(&context, request);
  smoke::v1::SubscribeResponse response;
  while (reader->Read(&response)) {
  }
  return reader->Finish();
}

void Roi(smoke::v1::SubscribeRequest* r, double x0, double x1) {
  smoke::v1::Box* box = r->mutable_region_of_interest();
  box->mutable_min_m()->set_x(x0);
  box->mutable_max_m()->set_x(x1);
  box->mutable_max_m()->set_y(1.0);
  box->mutable_max_m()->set_z(1.0);
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr auto kInvalid = grpc::StatusCode::INVALID_ARGUMENT;
constexpr auto kNotFound = grpc::StatusCode::NOT_FOUND;

std::vector<BadRequest> Table() {
  using CR = smoke::v1::CreateRoomRequest;
  using SR = smoke::v1::SubscribeRequest;
  return {
      {"CreateEmptyRoomId", [](Stub& s) { return Create(s, [](CR* r) { r->set_room_id(""); }); },
       kInvalid, "room_id: must match"},
      {"CreateRoomIdWithSpace",
       [](Stub& s) { return Create(s, [](CR* r) { r->set_room_id("a b"); }); }, kInvalid,
       "room_id"},
      {"CreateRoomIdTooLong",
       [](Stub& s) { return Create(s, [](CR* r) { r->set_room_id(std::string(65, 'a')); }); },
       kInvalid, "room_id"},
      {"CreateWithoutSource", [](Stub& s) { return Create(s, [](CR* r) { r->clear_source(); }); },
       kInvalid, "source: set scenario or room"},
      {"CreateZeroRoomSize",
       [](Stub& s) {
         return Create(s, [](CR* r) { r->mutable_scenario()->mutable_room()->mutable_size_m()->set_x(0); });
       },
       kInvalid, "scenario.room.size_m.x"},
      {"CreateNegativeCellSize",
       [](Stub& s) {
         return Create(s, [](CR* r) { r->mutable_scenario()->mutable_room()->set_cell_size_m(-1); });
       },
       kInvalid, "scenario.room.cell_size_m"},
      {"CreateFireAreaZero",
       [](Stub& s) {
         return Create(s, [](CR* r) { r->mutable_scenario()->mutable_fires(0)->set_area_m2(0); });
       },
       kInvalid, "scenario.fires[0].area_m2"},
      {"CreateFireOutsideRoom",
       [](Stub& s) {
         return Create(s, [](CR* r) {
           r->mutable_scenario()->mutable_fires(0)->mutable_position_m()->set_x(9.0);
         });
       },
       kInvalid, "scenario.fires[0].position_m"},
      {"CreateEventUnknownFire",
       [](Stub& s) {
         return Create(s, [](CR* r) {
           r->mutable_scenario()->mutable_events(0)->mutable_change_fire()->set_fire("nope");
         });
       },
       kInvalid, "scenario.events[0]"},
      {"CreateZeroTimeStep",
       [](Stub& s) {
         return Create(s, [](CR* r) { r->mutable_scenario()->mutable_settings()->set_dt_s(0); });
       },
       kInvalid, "scenario.settings.dt_s"},
      {"CreateRoomAloneNegativeHeight",
       [](Stub& s) {
         return Create(s, [](CR* r) {
           smoke::v1::Room room = r->scenario().room();
           room.mutable_size_m()->set_y(-1);
           *r->mutable_room() = room;
         });
       },
       kInvalid, "room.size_m.y"},
      {"CreateTimeScaleZero",
       [](Stub& s) { return Create(s, [](CR* r) { r->set_time_scale(0); }); }, kInvalid,
       "time_scale"},
      {"CreateTimeScaleNaN",
       [](Stub& s) { return Create(s, [](CR* r) { r->set_time_scale(kNaN); }); }, kInvalid,
       "time_scale"},
      {"CreateTimeScaleOverMax",
       [](Stub& s) { return Create(s, [](CR* r) { r->set_time_scale(1000); }); }, kInvalid,
       "time_scale: must be in [0.001, 50]"},
      {"CreateTimeScaleTiny",  // request_fuzzer: a wait of 1e306 s overflowed the clock
       [](Stub& s) { return Create(s, [](CR* r) { r->set_time_scale(1e-306); }); }, kInvalid,
       "time_scale: must be in [0.001, 50], got 1e-306"},
      {"CreateParticleBudgetOverLimit",
       [](Stub& s) {
         return Create(s, [](CR* r) {
           r->mutable_scenario()->mutable_settings()->set_particle_budget(300000);
         });
       },
       grpc::StatusCode::RESOURCE_EXHAUSTED, "scenario.settings.particle_budget"},
      {"CreateTooManyCells",
       [](Stub& s) {
         return Create(s, [](CR* r) {
           smoke::v1::Room* room = r->mutable_scenario()->mutable_room();
           room->mutable_size_m()->set_x(20);
           room->mutable_size_m()->set_y(2);
           room->mutable_size_m()->set_z(20);
           room->set_cell_size_m(0.05);
         });
       },
       grpc::StatusCode::RESOURCE_EXHAUSTED, "--max_cells_per_room"},
      {"CreateCellsPastInt64",  // counted without overflow, refused before any validation
       [](Stub& s) {
         return Create(s, [](CR* r) {
           smoke::v1::Room* room = r->mutable_scenario()->mutable_room();
           room->mutable_size_m()->set_x(1e300);
           room->set_cell_size_m(1e-300);
         });
       },
       grpc::StatusCode::RESOURCE_EXHAUSTED, "9e+18 grid cells"},
      // Sizes (issue #22): each was accepted, and then rode in every frame, status or list.
      {"CreateRoomNameMegabytes",
       [](Stub& s) {
         return Create(s, [](CR* r) {
           r->mutable_scenario()->mutable_room()->set_name(std::string(3 << 20, 'r'));
         });
       },
       kInvalid, "scenario.room.name: must be at most 64 bytes, got 3145728"},
      {"CreateFireNameMegabytes",
       [](Stub& s) {
         return Create(s, [](CR* r) {
           r->mutable_scenario()->mutable_fires(0)->set_name(std::string(2 << 20, 'f'));
         });
       },
       kInvalid, "scenario.fires[0].name: must be at most 64 bytes, got 2097152"},
      {"CreateFortyThousandProbes",  // GetRoomStatus grew to 6.6 MB
       [](Stub& s) {
         return Create(s, [](CR* r) {
           for (int i = 0; i < 40'000; ++i) {
             *r->mutable_scenario()->add_probes() = r->scenario().probes(0);
           }
         });
       },
       grpc::StatusCode::RESOURCE_EXHAUSTED,
       "scenario.probes: 40001 is over this server's per-room limit of 1024 "
       "(--max_probes_per_room)"},
      {"CreateFortyThousandFiresAndEvents",  // 3.4 s of CPU per request (quadratic lookup)
       [](Stub& s) {
         return Create(s, [](CR* r) {
           smoke::v1::Scenario* scenario = r->mutable_scenario();
           for (int i = 0; i < 40'000; ++i) {
             smoke::v1::Fire* fire = scenario->add_fires();
             *fire = scenario->fires(0);
             fire->set_name(absl::StrCat("fire", i));
             smoke::v1::Event* event = scenario->add_events();
             event->set_time_s(2.0);
             event->mutable_ignite_fire()->set_fire(fire->name());
           }
         });
       },
       grpc::StatusCode::RESOURCE_EXHAUSTED, "scenario.fires: 40002 is over this server's "
                                             "per-room limit of 256 (--max_fires_per_room)"},
      {"CreateSixtyThousandObstacles",  // 4.2 s of CPU: each filled the whole grid
       [](Stub& s) {
         return Create(s, [](CR* r) {
           smoke::v1::Room* room = r->mutable_scenario()->mutable_room();
           smoke::v1::Box whole;
           whole.mutable_max_m()->set_x(2.0);
           whole.mutable_max_m()->set_y(0.25);
           whole.mutable_max_m()->set_z(2.0);
           for (int i = 0; i < 60'000; ++i) *room->add_obstacles() = whole;
         });
       },
       kInvalid, "scenario.room.obstacles[32]: the obstacles up to here cover 2112 cells"},
      {"CreateNanosecondTimeStep",  // kept a core busy for ever with no frame
       [](Stub& s) {
         return Create(s, [](CR* r) { r->mutable_scenario()->mutable_settings()->set_dt_s(1e-9); });
       },
       kInvalid, "scenario.settings.dt_s: must be >= 0.001 s on a server"},
      {"CreateOverTheRequestSize",
       [](Stub& s) {
         return Create(s, [](CR* r) {
           r->mutable_scenario()->set_description(std::string(5 << 20, 'd'));
         });
       },
       grpc::StatusCode::RESOURCE_EXHAUSTED, "larger than max"},
      {"CreateExistingRoom", [](Stub& s) { return Create(s, [](CR* r) { r->set_room_id("r"); }); },
       grpc::StatusCode::ALREADY_EXISTS, "room_id: room \"r\" already exists"},
      {"GetUnknownRoom",
       [](Stub& s) {
         smoke::v1::GetRoomRequest r;
         r.set_room_id("nope");
         smoke::v1::RoomInfo info;
         return s.GetRoom(Context().get(), r, &info);
       },
       kNotFound, "room_id: no room \"nope\""},
      {"GetBadRoomId",
       [](Stub& s) {
         smoke::v1::GetRoomRequest r;
         r.set_room_id("../etc");
         smoke::v1::RoomInfo info;
         return s.GetRoom(Context().get(), r, &info);
       },
       kInvalid, "room_id"},
      {"DeleteUnknownRoom",
       [](Stub& s) {
         smoke::v1::DeleteRoomRequest r;
         r.set_room_id("nope");
         smoke::v1::DeleteRoomResponse out;
         return s.DeleteRoom(Context().get(), r, &out);
       },
       kNotFound, "room_id"},
      {"IgniteEmptyFire",
       [](Stub& s) {
         return Control<smoke::v1::IgniteFireRequest>(&Stub::IgniteFire, s, [](auto* r) { r->set_fire(""); });
       },
       kInvalid, "fire: is required"},
      {"IgniteFireNameTooLong",
       [](Stub& s) {
         return Control<smoke::v1::IgniteFireRequest>(&Stub::IgniteFire, s, [](auto* r) {
           r->set_fire(std::string(65, 'f'));
         });
       },
       kInvalid, "fire: must be at most 64 bytes, got 65"},
      {"IgniteUnknownFire",
       [](Stub& s) {
         return Control<smoke::v1::IgniteFireRequest>(&Stub::IgniteFire, s, [](auto* r) { r->set_fire("f9"); });
       },
       kNotFound, "f9"},
      {"IgniteUnknownRoom",
       [](Stub& s) {
         return Control<smoke::v1::IgniteFireRequest>(&Stub::IgniteFire, s, [](auto* r) {
           r->set_room_id("nope");
           r->set_fire("f1");
         });
       },
       kNotFound, "room_id"},
      {"ChangeFireNegativeRate",
       [](Stub& s) {
         return Control<smoke::v1::ChangeFireRequest>(&Stub::ChangeFire, s, [](auto* r) {
           r->set_fire("f1");
           r->set_emission_particles_per_s(-5);
         });
       },
       kInvalid, "emission_particles_per_s: must be in [0, 1e+09]"},
      {"ChangeFireHugeRate",  // a step's births would overflow the emitter's integer count
       [](Stub& s) {
         return Control<smoke::v1::ChangeFireRequest>(&Stub::ChangeFire, s, [](auto* r) {
           r->set_fire("f1");
           r->set_emission_particles_per_s(1e300);
         });
       },
       kInvalid, "emission_particles_per_s: must be in [0, 1e+09], got 1e+300"},
      {"ChangeFireInfiniteRate",
       [](Stub& s) {
         return Control<smoke::v1::ChangeFireRequest>(&Stub::ChangeFire, s, [](auto* r) {
           r->set_fire("f1");
           r->set_emission_particles_per_s(kInf);
         });
       },
       kInvalid, "emission_particles_per_s"},
      {"ChangeUnknownFire",
       [](Stub& s) {
         return Control<smoke::v1::ChangeFireRequest>(&Stub::ChangeFire, s, [](auto* r) {
           r->set_fire("f9");
           r->set_emission_particles_per_s(5);
         });
       },
       kNotFound, "f9"},
      {"ExtinguishUnknownFire",
       [](Stub& s) {
         return Control<smoke::v1::ExtinguishFireRequest>(&Stub::ExtinguishFire, s, [](auto* r) { r->set_fire("f9"); });
       },
       kNotFound, "f9"},
      {"SetOpeningEmptyName",
       [](Stub& s) {
         return Control<smoke::v1::SetOpeningRequest>(&Stub::SetOpening, s, [](auto* r) { r->set_opening(""); });
       },
       kInvalid, "opening: is required"},
      {"SetUnknownOpening",
       [](Stub& s) {
         return Control<smoke::v1::SetOpeningRequest>(&Stub::SetOpening, s, [](auto* r) {
           r->set_opening("window");
           r->set_open(true);
         });
       },
       kNotFound, "opening: no opening \"window\""},
      {"SetTimeScaleNegative",
       [](Stub& s) {
         return Control<smoke::v1::SetTimeScaleRequest>(&Stub::SetTimeScale, s, [](auto* r) { r->set_time_scale(-1); });
       },
       kInvalid, "time_scale"},
      {"SetTimeScaleTiny",
       [](Stub& s) {
         return Control<smoke::v1::SetTimeScaleRequest>(&Stub::SetTimeScale, s, [](auto* r) { r->set_time_scale(1e-306); });
       },
       kInvalid, "time_scale: must be in [0.001, 50]"},
      {"SetTimeScaleOverMax",
       [](Stub& s) {
         return Control<smoke::v1::SetTimeScaleRequest>(&Stub::SetTimeScale, s, [](auto* r) { r->set_time_scale(51); });
       },
       kInvalid, "time_scale"},
      {"PauseBadRoomId",
       [](Stub& s) {
         return Control<smoke::v1::PauseRoomRequest>(&Stub::PauseRoom, s, [](auto* r) { r->set_room_id("a/b"); });
       },
       kInvalid, "room_id"},
      {"ResetUnknownRoom",
       [](Stub& s) {
         return Control<smoke::v1::ResetRoomRequest>(&Stub::ResetRoom, s, [](auto* r) { r->set_room_id("nope"); });
       },
       kNotFound, "room_id"},
      {"StatusEmptyRoomId",
       [](Stub& s) {
         smoke::v1::GetRoomStatusRequest r;
         smoke::v1::RoomStatus out;
         return s.GetRoomStatus(Context().get(), r, &out);
       },
       kInvalid, "room_id"},
      {"SubscribeNoChannels", [](Stub& s) { return Subscribe(s, [](SR* r) { r->clear_channels(); }); },
       kInvalid, "channels: at least one"},
      {"SubscribeUnspecifiedChannel",
       [](Stub& s) {
         return Subscribe(s, [](SR* r) { r->set_channels(0, smoke::v1::CHANNEL_UNSPECIFIED); });
       },
       kInvalid, "channels[0]: unknown channel"},
      {"SubscribeRepeatedChannel",
       [](Stub& s) { return Subscribe(s, [](SR* r) { r->add_channels(CHANNEL_GRID); }); },
       kInvalid, "channels[1]: channel repeated"},
      {"SubscribeRateZero", [](Stub& s) { return Subscribe(s, [](SR* r) { r->set_rate_hz(0); }); },
       kInvalid, "rate_hz"},
      {"SubscribeRateTooHigh",
       [](Stub& s) { return Subscribe(s, [](SR* r) { r->set_rate_hz(1000); }); }, kInvalid,
       "rate_hz: must be in [0.01, 100]"},
      {"SubscribeRateTiny",  // the frame period 1 / (rate dt) overflowed uint64_t
       [](Stub& s) { return Subscribe(s, [](SR* r) { r->set_rate_hz(1e-300); }); }, kInvalid,
       "rate_hz: must be in [0.01, 100], got 1e-300"},
      {"SubscribeLodThree", [](Stub& s) { return Subscribe(s, [](SR* r) { r->set_lod(3); }); },
       kInvalid, "lod: must be 0, 1 or 2, got 3"},
      {"SubscribeRoiEmpty", [](Stub& s) { return Subscribe(s, [](SR* r) { Roi(r, 1.0, 1.0); }); },
       kInvalid, "region_of_interest.max_m.x"},
      {"SubscribeRoiOutsideRoom",
       [](Stub& s) { return Subscribe(s, [](SR* r) { Roi(r, 5.0, 6.0); }); }, kInvalid,
       "region_of_interest: does not overlap the room on x"},
      {"SubscribeRoiNaN", [](Stub& s) { return Subscribe(s, [](SR* r) { Roi(r, kNaN, 1.0); }); },
       kInvalid, "region_of_interest.min_m.x: must be finite"},
      {"SubscribeParticleBudgetZero",
       [](Stub& s) { return Subscribe(s, [](SR* r) { r->set_particle_budget(0); }); }, kInvalid,
       "particle_budget"},
      {"SubscribePositionBitsThree",
       [](Stub& s) { return Subscribe(s, [](SR* r) { r->set_position_bits(3); }); }, kInvalid,
       "position_bits: must be in [4, 20]"},
      {"SubscribePositionErrorTooSmall",
       [](Stub& s) { return Subscribe(s, [](SR* r) { r->set_max_position_error_m(1e-5); }); },
       kInvalid, "max_position_error_m: must be in [0.0005, 1] m"},
      {"SubscribePositionErrorNaN",
       [](Stub& s) { return Subscribe(s, [](SR* r) { r->set_max_position_error_m(kNaN); }); },
       kInvalid, "max_position_error_m"},
      {"SubscribeHeatBitsZero",
       [](Stub& s) { return Subscribe(s, [](SR* r) { r->set_heat_bits(0); }); }, kInvalid,
       "heat_bits: must be in [1, 8], got 0"},
      {"SubscribeUnknownRoom",
       [](Stub& s) { return Subscribe(s, [](SR* r) { r->set_room_id("nope"); }); }, kNotFound,
       "room_id: no room"},
  };
}

class BadRequestTest : public ::testing::TestWithParam<BadRequest> {
 protected:
  static void SetUpTestSuite() {
    server_ = new TestServer();
    auto stub = server_->Stub();
    CreateRoom(*stub, "r", SmallScenario(), 1.0, /*paused=*/true);
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  static TestServer* server_;
};

TestServer* BadRequestTest::server_ = nullptr;

TEST_P(BadRequestTest, GetsItsStatusAndLeavesTheRoomAlone) {
  auto stub = server_->Stub();
  smoke::v1::GetRoomRequest get;
  get.set_room_id("r");
  smoke::v1::RoomInfo before;
  ASSERT_TRUE(stub->GetRoom(Context().get(), get, &before).ok());

  const grpc::Status status = GetParam().call(*stub);
  EXPECT_EQ(status.error_code(), GetParam().code) << status.error_message();
  EXPECT_THAT(status.error_message(), ::testing::HasSubstr(GetParam().message));

  smoke::v1::RoomInfo after;
  ASSERT_TRUE(stub->GetRoom(Context().get(), get, &after).ok()) << "the server still answers";
  EXPECT_EQ(before.SerializeAsString(), after.SerializeAsString()) << "the room is unchanged";
}

INSTANTIATE_TEST_SUITE_P(Table, BadRequestTest, ::testing::ValuesIn(Table()),
                         [](const ::testing::TestParamInfo<BadRequest>& param_info) {
                           return param_info.param.name;
                         });

TEST(BadRequestTableTest, HasAtLeastThirtyRows) { EXPECT_GE(Table().size(), 30u); }

}  // namespace
}  // namespace smoke::testing
