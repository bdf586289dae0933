// libFuzzer target: SmokeService requests from untrusted bytes, sent to a real smoke-server.
//
// One in-process SmokeServer (insecure loopback, cpu backend, small per-room limits) runs for the
// whole fuzzing session with one room, kKnownRoomId, stepping at real time. Each input
// (format: fuzz_requests.h) is one request of one kind. The harness
//   1. works out what request validation (server/service/request_validation.h) says about it:
//      an error, or "valid, the outcome depends on the room";
//   2. sends it over gRPC and checks the answer: a validation error must reach the client
//      exactly (code and message); no call may end INTERNAL, UNKNOWN, UNAVAILABLE, or past its
//      deadline; a valid subscription's first frame must decode (codec::FrameDecoder);
//   3. puts the server back as it was (deletes rooms the input created, recreates the known room
//      when the input changed or deleted it), so that every input meets the same server;
//   4. checks the server still serves: GetRoomStatus on the known room answers OK.
// Any broken rule prints what happened and traps (a crash for libFuzzer).
//
// Created rooms run the cpu backend: a scenario asking for BACKEND_GPU or BACKEND_AUTO is
// switched to BACKEND_CPU before it is sent (a GPU room per input would open an EGL context per
// input; the GPU backend has its own suite).
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "codec/frame_codec.h"
#include "grpcpp/grpcpp.h"
#include "server/scenario/scenario_validator.h"
#include "server/service/request_validation.h"
#include "server/service/service_log.h"
#include "server/service/smoke_server.h"
#include "smoke/v1/service.grpc.pb.h"
#include "tests/fuzz/fuzz_requests.h"

namespace smoke::service::fuzz {
namespace {

using smoke::v1::SmokeService;

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "request_fuzzer: %s\n", what.c_str());
  std::fflush(stderr);
  __builtin_trap();
}

ServiceLimits FuzzLimits() {
  ServiceLimits limits;
  limits.max_rooms = 4;
  limits.max_cells_per_room = 4096;
  limits.max_particles_per_room = 2000;
  limits.max_total_cells = 4 * 4096;
  limits.max_total_particles = 4 * 2000;
  limits.max_subscribers = 8;
  limits.max_subscribers_per_room = 4;
  return limits;
}

// Real time (a step every 50 ms): faster would spend the fuzzer's cores on stepping.
constexpr double kKnownTimeScale = 1.0;

class Harness {
 public:
  Harness() {
    SetLogQuiet(true);
    SmokeServerOptions options;
    options.listen_address = "127.0.0.1:0";
    options.insecure = true;
    options.scheduler_threads = 1;
    options.sim.default_backend = smoke::v1::BACKEND_CPU;
    options.sim.solver_threads = 1;
    options.limits = FuzzLimits();
    options.shutdown_grace = absl::Milliseconds(100);
    absl::StatusOr<std::unique_ptr<SmokeServer>> server = SmokeServer::Start(options);
    if (!server.ok()) Fail(absl::StrCat("SmokeServer::Start: ", server.status().ToString()));
    server_ = *std::move(server);
    channel_ = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
    stub_ = SmokeService::NewStub(channel_);
    if (absl::Status s = scenario::ValidateScenario(KnownRoomScenario()); !s.ok()) {
      Fail(absl::StrCat("the known room's scenario: ", s.ToString()));
    }
    RecreateKnownRoom();
  }

  const ServiceLimits& limits() const { return limits_; }
  SmokeService::Stub& stub() { return *stub_; }
  double known_dt_s() const { return known_dt_s_; }
  const codec::AxisBox& known_bounds() const { return known_bounds_; }

  static std::unique_ptr<grpc::ClientContext> Context(std::chrono::milliseconds timeout) {
    auto ctx = std::make_unique<grpc::ClientContext>();
    ctx->set_deadline(std::chrono::system_clock::now() + timeout);
    return ctx;
  }

  // Deletes the known room if it is there and creates it afresh, running at kKnownTimeScale.
  void RecreateKnownRoom() {
    smoke::v1::DeleteRoomRequest del;
    del.set_room_id(kKnownRoomId);
    smoke::v1::DeleteRoomResponse deleted;
    const grpc::Status d = stub_->DeleteRoom(Context(kTimeout).get(), del, &deleted);
    if (!d.ok() && d.error_code() != grpc::StatusCode::NOT_FOUND) {
      Fail(absl::StrCat("DeleteRoom(known): ", static_cast<int>(d.error_code()), " ",
                        d.error_message()));
    }
    smoke::v1::CreateRoomRequest create;
    create.set_room_id(kKnownRoomId);
    *create.mutable_scenario() = KnownRoomScenario();
    create.set_time_scale(kKnownTimeScale);
    smoke::v1::RoomInfo info;
    const grpc::Status c = stub_->CreateRoom(Context(kTimeout).get(), create, &info);
    if (!c.ok()) {
      Fail(absl::StrCat("CreateRoom(known): ", static_cast<int>(c.error_code()), " ",
                        c.error_message()));
    }
    known_dt_s_ = info.dt_s();
    known_bounds_.max_m = {info.size_m().x(), info.size_m().y(), info.size_m().z()};
  }

  static constexpr std::chrono::milliseconds kTimeout{10'000};

 private:
  const ServiceLimits limits_ = FuzzLimits();
  std::unique_ptr<SmokeServer> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<SmokeService::Stub> stub_;
  double known_dt_s_ = 0.0;
  codec::AxisBox known_bounds_;
};

Harness& GetHarness() {
  static Harness* harness = new Harness();  // lives for the whole run, never destroyed
  return *harness;
}

// What validation says about a request that names `room_id`, in the handlers' order: the id,
// then whether the room exists (only the known one does), then the request's own fields.
absl::Status RoomVerdict(absl::string_view room_id) {
  if (absl::Status s = ValidateRoomId(room_id); !s.ok()) return s;
  if (room_id != kKnownRoomId) {
    return absl::NotFoundError(absl::StrCat("room_id: no room \"", room_id, "\""));
  }
  return absl::OkStatus();
}

// A call's outcome against the verdict. A verdict error must be what the client sees; a valid
// request may still be refused by the room (unknown fire, wrong kind of control), never with a
// code that means the server broke.
void CheckOutcome(absl::string_view what, const absl::Status& verdict, const grpc::Status& got,
                  bool may_run_out = false) {
  const auto code = static_cast<absl::StatusCode>(got.error_code());
  if (!verdict.ok()) {
    if (code != verdict.code() || got.error_message() != verdict.message()) {
      Fail(absl::StrCat(what, ": validation says ", verdict.ToString(), " but the call returned ",
                        absl::StatusCodeToString(code), ": ", got.error_message()));
    }
    return;
  }
  switch (code) {
    case absl::StatusCode::kOk:
    case absl::StatusCode::kNotFound:
    case absl::StatusCode::kFailedPrecondition:
    case absl::StatusCode::kInvalidArgument:
    case absl::StatusCode::kAlreadyExists:
      return;
    case absl::StatusCode::kResourceExhausted:
      if (may_run_out) return;
      break;
    default:
      break;
  }
  Fail(absl::StrCat(what, ": a valid request ended ", absl::StatusCodeToString(code), ": ",
                    got.error_message()));
}

// Sends a unary request and checks its outcome; true when it succeeded.
template <typename Request, typename Response>
bool Unary(grpc::Status (SmokeService::Stub::*method)(grpc::ClientContext*, const Request&,
                                                       Response*),
           absl::string_view what, const Request& request, const absl::Status& verdict,
           Response* response, bool may_run_out = false) {
  Harness& h = GetHarness();
  const grpc::Status got = (h.stub().*method)(Harness::Context(Harness::kTimeout).get(), request,
                                              response);
  CheckOutcome(what, verdict, got, may_run_out);
  return got.ok();
}

// A status answer names the room it was asked about.
void CheckRoomStatus(absl::string_view what, const smoke::v1::RoomStatus& status,
                     absl::string_view room_id) {
  if (status.room_id() != room_id) {
    Fail(absl::StrCat(what, ": answered for room \"", status.room_id(), "\", asked about \"",
                      room_id, "\""));
  }
}

void RunCreateRoom(smoke::v1::CreateRoomRequest request) {
  if (request.has_scenario()) {
    smoke::v1::SimSettings* settings = request.mutable_scenario()->mutable_settings();
    if (settings->backend() == smoke::v1::BACKEND_GPU ||
        settings->backend() == smoke::v1::BACKEND_AUTO) {
      settings->set_backend(smoke::v1::BACKEND_CPU);
    }
  }
  Harness& h = GetHarness();
  const absl::StatusOr<smoke::v1::Scenario> verdict = ScenarioFromRequest(request, h.limits());
  smoke::v1::RoomInfo info;
  if (!Unary(&SmokeService::Stub::CreateRoom, "CreateRoom", request, verdict.status(), &info,
             /*may_run_out=*/true)) {
    return;
  }
  if (info.room_id() != request.room_id() || info.backend() != "cpu") {
    Fail(absl::StrCat("CreateRoom: RoomInfo for \"", info.room_id(), "\" on backend \"",
                      info.backend(), "\", asked for \"", request.room_id(), "\" on cpu"));
  }
  smoke::v1::DeleteRoomRequest del;
  del.set_room_id(request.room_id());
  smoke::v1::DeleteRoomResponse deleted;
  Unary(&SmokeService::Stub::DeleteRoom, "DeleteRoom(created)", del, absl::OkStatus(), &deleted);
}

// A subscription: reads the first frame (due within two steps at the default rate) or gives up
// after a short deadline, then cancels.
void RunSubscribe(const smoke::v1::SubscribeRequest& request) {
  Harness& h = GetHarness();
  absl::Status verdict = RoomVerdict(request.room_id());
  if (verdict.ok()) {
    verdict = SettingFromRequest(request, h.known_dt_s(), h.known_bounds(), h.limits()).status();
  }
  // A refusal comes at once, however loaded the machine: wait for it. A valid stream gets a
  // short deadline, as nothing may be due for a while at a low rate.
  std::unique_ptr<grpc::ClientContext> ctx = Harness::Context(
      verdict.ok() ? std::chrono::milliseconds(150) : Harness::kTimeout);
  std::unique_ptr<grpc::ClientReader<smoke::v1::SubscribeResponse>> reader =
      h.stub().Subscribe(ctx.get(), request);
  smoke::v1::SubscribeResponse response;
  const bool got_frame = reader->Read(&response);
  if (got_frame) {
    if (!verdict.ok()) {
      Fail(absl::StrCat("Subscribe: a frame for an invalid request: ", verdict.ToString()));
    }
    codec::FrameDecoder decoder;
    codec::DecodedFrame frame;
    if (absl::Status s = decoder.Decode(response.frame(), &frame); !s.ok()) {
      Fail(absl::StrCat("Subscribe: the first frame does not decode: ", s.ToString()));
    }
    ctx->TryCancel();
    while (reader->Read(&response)) {
    }
  }
  const grpc::Status status = reader->Finish();
  if (!verdict.ok()) {
    CheckOutcome("Subscribe", verdict, status);
    return;
  }
  // Valid: it streamed until we cancelled, or nothing was due before the deadline (a low rate),
  // or the room refused it (its subscriber limit, with cancelled streams not yet reaped).
  if (status.error_code() == grpc::StatusCode::CANCELLED ||
      status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
    return;
  }
  CheckOutcome("Subscribe", verdict, status, /*may_run_out=*/true);
}

template <typename Request>
bool Parse(const uint8_t* data, size_t size, uint8_t flags, Request* request) {
  if (!request->ParseFromArray(data, static_cast<int>(size))) return false;
  if ((flags & kUseKnownRoom) != 0) request->set_room_id(kKnownRoomId);
  return true;
}

// Runs one input; returns true when it may have changed or removed the known room.
bool RunInput(RequestKind kind, uint8_t flags, const uint8_t* data, size_t size) {
  Harness& h = GetHarness();
  smoke::v1::RoomStatus status;
  switch (kind) {
    case RequestKind::kCreateRoom: {
      smoke::v1::CreateRoomRequest r;
      if (!Parse(data, size, flags, &r)) return false;
      RunCreateRoom(r);
      return false;
    }
    case RequestKind::kGetRoom: {
      smoke::v1::GetRoomRequest r;
      if (!Parse(data, size, flags, &r)) return false;
      smoke::v1::RoomInfo info;
      if (Unary(&SmokeService::Stub::GetRoom, "GetRoom", r, RoomVerdict(r.room_id()), &info) &&
          info.room_id() != r.room_id()) {
        Fail("GetRoom: RoomInfo for another room");
      }
      return false;
    }
    case RequestKind::kListRooms: {
      smoke::v1::ListRoomsRequest r;
      if (!r.ParseFromArray(data, static_cast<int>(size))) return false;
      smoke::v1::ListRoomsResponse list;
      Unary(&SmokeService::Stub::ListRooms, "ListRooms", r, absl::OkStatus(), &list);
      if (list.rooms_size() != 1 || list.rooms(0).room_id() != kKnownRoomId) {
        Fail(absl::StrCat("ListRooms: ", list.rooms_size(), " rooms, expected only the known one"));
      }
      return false;
    }
    case RequestKind::kDeleteRoom: {
      smoke::v1::DeleteRoomRequest r;
      if (!Parse(data, size, flags, &r)) return false;
      smoke::v1::DeleteRoomResponse deleted;
      return Unary(&SmokeService::Stub::DeleteRoom, "DeleteRoom", r, RoomVerdict(r.room_id()),
                   &deleted);
    }
    case RequestKind::kIgniteFire:
    case RequestKind::kExtinguishFire: {
      // The same two fields; the handlers differ only in the control.
      smoke::v1::IgniteFireRequest r;
      if (!Parse(data, size, flags, &r)) return false;
      absl::Status verdict = RoomVerdict(r.room_id());
      if (verdict.ok()) verdict = ValidateName("fire", r.fire());
      bool ok = false;
      if (kind == RequestKind::kIgniteFire) {
        ok = Unary(&SmokeService::Stub::IgniteFire, "IgniteFire", r, verdict, &status);
      } else {
        smoke::v1::ExtinguishFireRequest e;
        e.set_room_id(r.room_id());
        e.set_fire(r.fire());
        ok = Unary(&SmokeService::Stub::ExtinguishFire, "ExtinguishFire", e, verdict, &status);
      }
      if (ok) CheckRoomStatus("IgniteFire/ExtinguishFire", status, r.room_id());
      return ok;
    }
    case RequestKind::kChangeFire: {
      smoke::v1::ChangeFireRequest r;
      if (!Parse(data, size, flags, &r)) return false;
      absl::Status verdict = RoomVerdict(r.room_id());
      if (verdict.ok()) verdict = ValidateName("fire", r.fire());
      if (verdict.ok()) {
        verdict = r.has_hrr_kw() ? ValidateRate("hrr_kw", r.hrr_kw())
                                 : ValidateRate("emission_particles_per_s",
                                                r.emission_particles_per_s());
      }
      const bool ok = Unary(&SmokeService::Stub::ChangeFire, "ChangeFire", r, verdict, &status);
      if (ok) CheckRoomStatus("ChangeFire", status, r.room_id());
      return ok;
    }
    case RequestKind::kSetOpening: {
      smoke::v1::SetOpeningRequest r;
      if (!Parse(data, size, flags, &r)) return false;
      absl::Status verdict = RoomVerdict(r.room_id());
      if (verdict.ok()) verdict = ValidateName("opening", r.opening());
      const bool ok = Unary(&SmokeService::Stub::SetOpening, "SetOpening", r, verdict, &status);
      if (ok) CheckRoomStatus("SetOpening", status, r.room_id());
      return ok;
    }
    case RequestKind::kPauseRoom:
    case RequestKind::kResumeRoom:
    case RequestKind::kResetRoom: {
      smoke::v1::PauseRoomRequest r;  // room_id alone, as Resume and Reset
      if (!Parse(data, size, flags, &r)) return false;
      const absl::Status verdict = RoomVerdict(r.room_id());
      bool ok = false;
      if (kind == RequestKind::kPauseRoom) {
        ok = Unary(&SmokeService::Stub::PauseRoom, "PauseRoom", r, verdict, &status);
      } else if (kind == RequestKind::kResumeRoom) {
        smoke::v1::ResumeRoomRequest resume;
        resume.set_room_id(r.room_id());
        ok = Unary(&SmokeService::Stub::ResumeRoom, "ResumeRoom", resume, verdict, &status);
      } else {
        smoke::v1::ResetRoomRequest reset;
        reset.set_room_id(r.room_id());
        ok = Unary(&SmokeService::Stub::ResetRoom, "ResetRoom", reset, verdict, &status);
      }
      if (ok) CheckRoomStatus("Pause/Resume/ResetRoom", status, r.room_id());
      if (ok && kind != RequestKind::kResetRoom &&
          status.paused() != (kind == RequestKind::kPauseRoom)) {
        Fail(absl::StrCat("Pause/ResumeRoom: room paused = ", status.paused(), " after ",
                          kind == RequestKind::kPauseRoom ? "PauseRoom" : "ResumeRoom"));
      }
      return ok;
    }
    case RequestKind::kSetTimeScale: {
      smoke::v1::SetTimeScaleRequest r;
      if (!Parse(data, size, flags, &r)) return false;
      absl::Status verdict = RoomVerdict(r.room_id());
      if (verdict.ok()) {
        verdict = ValidateTimeScale("time_scale", r.time_scale(), h.limits().max_time_scale);
      }
      const bool ok =
          Unary(&SmokeService::Stub::SetTimeScale, "SetTimeScale", r, verdict, &status);
      if (ok && status.time_scale() != r.time_scale()) {
        Fail(absl::StrCat("SetTimeScale: asked for ", r.time_scale(), ", status says ",
                          status.time_scale()));
      }
      return ok;
    }
    case RequestKind::kGetRoomStatus: {
      smoke::v1::GetRoomStatusRequest r;
      if (!Parse(data, size, flags, &r)) return false;
      if (Unary(&SmokeService::Stub::GetRoomStatus, "GetRoomStatus", r, RoomVerdict(r.room_id()),
                &status)) {
        CheckRoomStatus("GetRoomStatus", status, r.room_id());
      }
      return false;
    }
    case RequestKind::kSubscribe: {
      smoke::v1::SubscribeRequest r;
      if (!Parse(data, size, flags, &r)) return false;
      RunSubscribe(r);
      return false;
    }
  }
  return false;
}

}  // namespace
}  // namespace smoke::service::fuzz

// CreateRoom may carry mesh bytes, which reach assimp: Debian's assimp 5.2.5 leaks the meshes
// its OBJ importer built when a later face index is out of range (assimp issue #4131, fixed
// after 5.2.5), as mesh_import_fuzzer.cc says; leaks in our own code are still reported.
extern "C" const char* __lsan_default_suppressions() { return "leak:libassimp.so\n"; }

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fuzz = smoke::service::fuzz;
  if (size < 2) return 0;
  fuzz::Harness& h = fuzz::GetHarness();
  const auto kind = static_cast<fuzz::RequestKind>(data[0] % fuzz::kRequestKinds);
  if (fuzz::RunInput(kind, data[1], data + 2, size - 2)) h.RecreateKnownRoom();

  // Still serving: the known room answers.
  smoke::v1::GetRoomStatusRequest ask;
  ask.set_room_id(fuzz::kKnownRoomId);
  smoke::v1::RoomStatus status;
  const grpc::Status got = h.stub().GetRoomStatus(
      fuzz::Harness::Context(fuzz::Harness::kTimeout).get(), ask, &status);
  if (!got.ok() || status.room_id() != fuzz::kKnownRoomId) {
    fuzz::Fail(absl::StrCat("GetRoomStatus(known) after the input: ",
                            static_cast<int>(got.error_code()), " ",
                            got.error_message()));
  }
  return 0;
}
