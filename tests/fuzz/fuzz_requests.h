// The request fuzzer's input format and the requests its seeds are made of, shared by
// request_fuzzer.cc and make_fuzz_seeds.cc.
//
// Input format (request_fuzzer):
//   byte 0   the request kind: RequestKind, modulo kRequestKinds;
//   byte 1   flags: bit 0 (kUseKnownRoom) replaces the request's room_id with kKnownRoomId, so
//            that mutations of the body reach a room that exists;
//   rest     a serialized request of that kind (CreateRoomRequest, IgniteFireRequest, ...).
// make_fuzz_seeds writes RequestSeeds() in this format: one valid request of every kind, some on
// the known room and some on rooms that do not exist, and a few invalid ones.
#ifndef SMOKE_TESTS_FUZZ_FUZZ_REQUESTS_H_
#define SMOKE_TESTS_FUZZ_FUZZ_REQUESTS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "google/protobuf/message.h"
#include "smoke/v1/scenario.pb.h"
#include "smoke/v1/service.pb.h"

namespace smoke::service::fuzz {

enum class RequestKind : uint8_t {
  kCreateRoom,
  kGetRoom,
  kListRooms,
  kDeleteRoom,
  kIgniteFire,
  kChangeFire,
  kExtinguishFire,
  kSetOpening,
  kPauseRoom,
  kResumeRoom,
  kSetTimeScale,
  kResetRoom,
  kGetRoomStatus,
  kSubscribe,
};
inline constexpr int kRequestKinds = 14;
inline constexpr uint8_t kUseKnownRoom = 1;

// The room the fuzzer keeps on its server; every input ends with a GetRoomStatus on it.
inline constexpr char kKnownRoomId[] = "known";

// 2 x 1.5 x 2 m at 0.25 m (384 cells), cpu backend: a bare source "bare" burning, a 40 kW steady
// fire "sofa" not yet ignited, door "door" closed, probe "head".
inline smoke::v1::Scenario KnownRoomScenario() {
  smoke::v1::Scenario s;
  s.set_name("fuzz-known-room");
  smoke::v1::Room* room = s.mutable_room();
  room->set_name("known");
  room->mutable_size_m()->set_x(2.0);
  room->mutable_size_m()->set_y(1.5);
  room->mutable_size_m()->set_z(2.0);
  room->set_cell_size_m(0.25);
  smoke::v1::Opening* door = room->add_openings();
  door->set_name("door");
  door->set_kind(smoke::v1::OPENING_KIND_DOOR);
  door->set_wall(smoke::v1::WALL_X_MAX);
  door->set_u_min_m(0.5);
  door->set_u_max_m(1.25);
  door->set_v_min_m(0.0);
  door->set_v_max_m(1.25);
  s.mutable_settings()->set_backend(smoke::v1::BACKEND_CPU);
  s.mutable_settings()->set_particle_budget(1500);
  s.mutable_settings()->set_seed(3);
  smoke::v1::Fire* bare = s.add_fires();
  bare->set_name("bare");
  bare->mutable_position_m()->set_x(1.0);
  bare->mutable_position_m()->set_z(1.0);
  bare->set_area_m2(0.25);
  bare->set_emission_particles_per_s(500.0);
  bare->set_ignited(true);
  smoke::v1::Fire* sofa = s.add_fires();
  sofa->set_name("sofa");
  sofa->mutable_position_m()->set_x(0.5);
  sofa->mutable_position_m()->set_z(1.5);
  sofa->set_area_m2(0.5);
  sofa->mutable_hrr()->mutable_steady()->set_hrr_kw(40.0);
  smoke::v1::Probe* head = s.add_probes();
  head->set_name("head");
  head->mutable_position_m()->set_x(1.2);
  head->mutable_position_m()->set_y(1.2);
  head->mutable_position_m()->set_z(1.2);
  return s;
}

inline std::string RequestInput(RequestKind kind, uint8_t flags,
                                const google::protobuf::Message& request) {
  std::string out;
  out.push_back(static_cast<char>(kind));
  out.push_back(static_cast<char>(flags));
  out += request.SerializeAsString();
  return out;
}

// The seed inputs: real encodings of every request kind.
inline std::vector<std::string> RequestSeeds() {
  std::vector<std::string> out;
  const std::string known = kKnownRoomId;
  {
    smoke::v1::CreateRoomRequest r;
    r.set_room_id("fuzz-room");
    *r.mutable_scenario() = KnownRoomScenario();
    r.set_time_scale(4.0);
    out.push_back(RequestInput(RequestKind::kCreateRoom, 0, r));
    r.set_start_paused(true);
    r.mutable_scenario()->mutable_room()->set_cell_size_m(0.0);  // invalid
    out.push_back(RequestInput(RequestKind::kCreateRoom, 0, r));
    smoke::v1::CreateRoomRequest bare_room;
    bare_room.set_room_id("room-only");
    *bare_room.mutable_room() = KnownRoomScenario().room();
    out.push_back(RequestInput(RequestKind::kCreateRoom, 0, bare_room));
    out.push_back(RequestInput(RequestKind::kCreateRoom, kUseKnownRoom, bare_room));  // exists
  }
  {
    smoke::v1::GetRoomRequest r;
    r.set_room_id(known);
    out.push_back(RequestInput(RequestKind::kGetRoom, 0, r));
    r.set_room_id("no such room!");  // not a valid id
    out.push_back(RequestInput(RequestKind::kGetRoom, 0, r));
  }
  out.push_back(RequestInput(RequestKind::kListRooms, 0, smoke::v1::ListRoomsRequest()));
  {
    smoke::v1::DeleteRoomRequest r;
    r.set_room_id("missing");
    out.push_back(RequestInput(RequestKind::kDeleteRoom, 0, r));
    out.push_back(RequestInput(RequestKind::kDeleteRoom, kUseKnownRoom, r));
  }
  for (const char* fire : {"bare", "sofa", "nothing"}) {
    smoke::v1::IgniteFireRequest ignite;
    ignite.set_room_id(known);
    ignite.set_fire(fire);
    out.push_back(RequestInput(RequestKind::kIgniteFire, 0, ignite));
    smoke::v1::ExtinguishFireRequest out_req;
    out_req.set_room_id(known);
    out_req.set_fire(fire);
    out.push_back(RequestInput(RequestKind::kExtinguishFire, 0, out_req));
  }
  {
    smoke::v1::ChangeFireRequest r;
    r.set_room_id(known);
    r.set_fire("sofa");
    r.set_hrr_kw(120.0);
    out.push_back(RequestInput(RequestKind::kChangeFire, 0, r));
    r.set_fire("bare");
    out.push_back(RequestInput(RequestKind::kChangeFire, 0, r));  // FailedPrecondition
    r.clear_hrr_kw();
    r.set_emission_particles_per_s(900.0);
    out.push_back(RequestInput(RequestKind::kChangeFire, 0, r));
    r.set_emission_particles_per_s(-1.0);
    out.push_back(RequestInput(RequestKind::kChangeFire, 0, r));
  }
  {
    smoke::v1::SetOpeningRequest r;
    r.set_room_id(known);
    r.set_opening("door");
    r.set_open(true);
    out.push_back(RequestInput(RequestKind::kSetOpening, 0, r));
    r.set_opening("window");
    out.push_back(RequestInput(RequestKind::kSetOpening, 0, r));
  }
  {
    smoke::v1::PauseRoomRequest pause;
    pause.set_room_id(known);
    out.push_back(RequestInput(RequestKind::kPauseRoom, 0, pause));
    smoke::v1::ResumeRoomRequest resume;
    resume.set_room_id(known);
    out.push_back(RequestInput(RequestKind::kResumeRoom, 0, resume));
    smoke::v1::SetTimeScaleRequest scale;
    scale.set_room_id(known);
    scale.set_time_scale(50.0);
    out.push_back(RequestInput(RequestKind::kSetTimeScale, 0, scale));
    scale.set_time_scale(1e9);
    out.push_back(RequestInput(RequestKind::kSetTimeScale, 0, scale));
    smoke::v1::ResetRoomRequest reset;
    reset.set_room_id(known);
    out.push_back(RequestInput(RequestKind::kResetRoom, 0, reset));
    smoke::v1::GetRoomStatusRequest status;
    status.set_room_id(known);
    out.push_back(RequestInput(RequestKind::kGetRoomStatus, 0, status));
  }
  {
    smoke::v1::SubscribeRequest r;
    r.set_room_id(known);
    r.add_channels(smoke::v1::CHANNEL_GRID);
    r.add_channels(smoke::v1::CHANNEL_PARTICLES);
    r.add_channels(smoke::v1::CHANNEL_METRICS);
    r.set_rate_hz(100.0);
    out.push_back(RequestInput(RequestKind::kSubscribe, 0, r));
    r.set_lod(1);
    r.mutable_region_of_interest()->mutable_min_m()->set_x(0.5);
    r.mutable_region_of_interest()->mutable_max_m()->set_x(1.5);
    r.mutable_region_of_interest()->mutable_max_m()->set_y(1.5);
    r.mutable_region_of_interest()->mutable_max_m()->set_z(2.0);
    r.set_particle_budget(100);
    r.set_max_position_error_m(0.01);
    r.set_heat_bits(5);
    out.push_back(RequestInput(RequestKind::kSubscribe, 0, r));
    r.add_channels(smoke::v1::CHANNEL_GRID);  // repeated channel: invalid
    out.push_back(RequestInput(RequestKind::kSubscribe, 0, r));
  }
  return out;
}

}  // namespace smoke::service::fuzz

#endif  // SMOKE_TESTS_FUZZ_FUZZ_REQUESTS_H_
