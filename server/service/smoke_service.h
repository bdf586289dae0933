// SmokeServiceImpl: smoke.v1.SmokeService (proto/smoke/v1/service.proto) on the gRPC callback
// API. Every call is authorised first (TokenStore: UNAUTHENTICATED / PERMISSION_DENIED), checked
// against its deadline, validated (request_validation.h), then applied to the RoomRegistry; the
// absl::Status of the outcome becomes the call's grpc::Status at one place (ToGrpcStatus).
//
// Every method is raw (see SmokeServiceRawBase); for Subscribe that also means the frame bytes a
// FrameHub encodes once are written, unchanged and shared, inside each subscriber's
// SubscribeResponse. Each stream has a bounded latest-wins queue
// (ServiceLimits::subscriber_queue_frames) and one write in flight; the next write starts from
// OnWriteDone, so a slow client only ever loses its own frames.
//
// Logging (service_log.h): a call is logged by its method, its room id (only as validated, or
// escaped) and its caller's name, after authorisation; a failed authorisation only by method
// and peer, at most kAuthFailureLogBurst lines a second, and other errors at most
// kErrorLogBurst a second, on `clock`.
//
// Thread-safety: thread-safe; handlers run on gRPC's callback threads.
#ifndef SMOKE_SERVER_SERVICE_SMOKE_SERVICE_H_
#define SMOKE_SERVER_SERVICE_SMOKE_SERVICE_H_

#include <atomic>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "grpcpp/grpcpp.h"
#include "server/service/room_registry.h"
#include "server/clock/clock.h"
#include "server/service/server_metrics.h"
#include "server/service/service_log.h"
#include "server/service/token_store.h"
// The generated bases declare each method in several forms (sync, callback, raw); overriding
// the callback and raw forms hides the others on purpose. GCC reports it at the generated lines,
// so the pragma spans the include and the class.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Woverloaded-virtual"
#include "smoke/v1/service.grpc.pb.h"

namespace smoke::service {

// Every method is raw (request and response as bytes): the typed callback handlers that gRPC
// generates answer request bytes that do not parse UNIMPLEMENTED with an empty message, before
// any code of ours runs (grpc 1.51 CallbackUnaryHandler); raw, the service parses them itself
// and answers INVALID_ARGUMENT naming the request type.
using SmokeService = smoke::v1::SmokeService;
using SmokeServiceRawBase =
    SmokeService::WithRawCallbackMethod_CreateRoom<
    SmokeService::WithRawCallbackMethod_GetRoom<
    SmokeService::WithRawCallbackMethod_ListRooms<
    SmokeService::WithRawCallbackMethod_DeleteRoom<
    SmokeService::WithRawCallbackMethod_IgniteFire<
    SmokeService::WithRawCallbackMethod_ChangeFire<
    SmokeService::WithRawCallbackMethod_ExtinguishFire<
    SmokeService::WithRawCallbackMethod_SetOpening<
    SmokeService::WithRawCallbackMethod_PauseRoom<
    SmokeService::WithRawCallbackMethod_ResumeRoom<
    SmokeService::WithRawCallbackMethod_SetTimeScale<
    SmokeService::WithRawCallbackMethod_ResetRoom<
    SmokeService::WithRawCallbackMethod_GetRoomStatus<
    SmokeService::WithRawCallbackMethod_Subscribe<
    SmokeService::CallbackService>>>>>>>>>>>>>>;

class SmokeServiceImpl final : public SmokeServiceRawBase {
 public:
  static constexpr int kAuthFailureLogBurst = 10;
  static constexpr int kErrorLogBurst = 100;

  // Everything borrowed must outlive the service.
  SmokeServiceImpl(RoomRegistry* rooms, const TokenStore* tokens, ServerMetrics* metrics,
                   Clock* clock = RealClock());

  // New calls fail with UNAVAILABLE; open streams end with UNAVAILABLE.
  void BeginShutdown();

  grpc::ServerUnaryReactor* CreateRoom(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* GetRoom(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* ListRooms(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* DeleteRoom(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* IgniteFire(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* ChangeFire(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* ExtinguishFire(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* SetOpening(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* PauseRoom(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* ResumeRoom(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* SetTimeScale(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* ResetRoom(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* GetRoomStatus(grpc::CallbackServerContext* ctx,
                                     const grpc::ByteBuffer* request,
                                     grpc::ByteBuffer* response) override;
  grpc::ServerWriteReactor<grpc::ByteBuffer>* Subscribe(grpc::CallbackServerContext* ctx,
                                                        const grpc::ByteBuffer* request) override;

 private:
  class SubscribeReactor;

  // The typed handlers behind the raw methods.
  absl::Status HandleCreateRoom(grpc::CallbackServerContext* ctx, const smoke::v1::CreateRoomRequest* request,
      smoke::v1::RoomInfo* response);
  absl::Status HandleGetRoom(grpc::CallbackServerContext* ctx, const smoke::v1::GetRoomRequest* request,
      smoke::v1::RoomInfo* response);
  absl::Status HandleListRooms(grpc::CallbackServerContext* ctx, const smoke::v1::ListRoomsRequest* request,
      smoke::v1::ListRoomsResponse* response);
  absl::Status HandleDeleteRoom(grpc::CallbackServerContext* ctx, const smoke::v1::DeleteRoomRequest* request,
      smoke::v1::DeleteRoomResponse* response);
  absl::Status HandleIgniteFire(grpc::CallbackServerContext* ctx, const smoke::v1::IgniteFireRequest* request,
      smoke::v1::RoomStatus* response);
  absl::Status HandleChangeFire(grpc::CallbackServerContext* ctx, const smoke::v1::ChangeFireRequest* request,
      smoke::v1::RoomStatus* response);
  absl::Status HandleExtinguishFire(grpc::CallbackServerContext* ctx, const smoke::v1::ExtinguishFireRequest* request,
      smoke::v1::RoomStatus* response);
  absl::Status HandleSetOpening(grpc::CallbackServerContext* ctx, const smoke::v1::SetOpeningRequest* request,
      smoke::v1::RoomStatus* response);
  absl::Status HandlePauseRoom(grpc::CallbackServerContext* ctx, const smoke::v1::PauseRoomRequest* request,
      smoke::v1::RoomStatus* response);
  absl::Status HandleResumeRoom(grpc::CallbackServerContext* ctx, const smoke::v1::ResumeRoomRequest* request,
      smoke::v1::RoomStatus* response);
  absl::Status HandleSetTimeScale(grpc::CallbackServerContext* ctx, const smoke::v1::SetTimeScaleRequest* request,
      smoke::v1::RoomStatus* response);
  absl::Status HandleResetRoom(grpc::CallbackServerContext* ctx, const smoke::v1::ResetRoomRequest* request,
      smoke::v1::RoomStatus* response);
  absl::Status HandleGetRoomStatus(grpc::CallbackServerContext* ctx, const smoke::v1::GetRoomStatusRequest* request,
      smoke::v1::RoomStatus* response);

  // A raw unary method: parses the request (INVALID_ARGUMENT naming its type when it does not
  // parse, after authorisation), runs `handle`, serialises its response and finishes.
  template <typename Request, typename Response>
  grpc::ServerUnaryReactor* Raw(grpc::CallbackServerContext* ctx,
                                const grpc::ByteBuffer* request_bytes,
                                grpc::ByteBuffer* response_bytes, absl::string_view method, Role role,
                                absl::Status (SmokeServiceImpl::*handle)(grpc::CallbackServerContext*,
                                                                         const Request*, Response*));
  // Authorisation, deadline and shutdown checks every call starts with.
  absl::StatusOr<Caller> Admit(grpc::CallbackServerContext* ctx, Role role) const;
  // The shared shape of every unary call: Admit, run `body`, count, log; the outcome. `room_id`
  // is the request's (empty for none), logged only as LogOutcome says.
  template <typename Body>
  absl::Status Unary(grpc::CallbackServerContext* ctx, absl::string_view method,
                                  absl::string_view room_id, Role role, bool log, Body&& body);
  // One line for a call's outcome (see the logging rules above).
  void LogOutcome(grpc::CallbackServerContext* ctx, absl::string_view method,
                  absl::string_view room_id, const absl::StatusOr<Caller>& caller,
                  const absl::Status& status);
  // The shared shape of the room controls: find the room, run `control`, answer its status.
  template <typename Control>
  absl::Status RoomControl(grpc::CallbackServerContext* ctx,
                                        absl::string_view method, absl::string_view room_id,
                                        smoke::v1::RoomStatus* response, Control&& control);

  RoomRegistry* const rooms_;
  const TokenStore* const tokens_;
  ServerMetrics* const metrics_;
  std::atomic<bool> shutting_down_{false};
  LogRateLimiter auth_failure_log_;
  LogRateLimiter error_log_;
};
#pragma GCC diagnostic pop

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_SMOKE_SERVICE_H_
