#include "server/service/smoke_service.h"

#include <chrono>
#include <deque>
#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "codec/frame_codec.h"
#include "server/service/grpc_status.h"
#include "server/service/request_validation.h"
#include "server/service/service_log.h"

namespace smoke::service {
namespace {

absl::string_view AsAbsl(grpc::string_ref s) { return absl::string_view(s.data(), s.size()); }

}  // namespace

// One Subscribe stream: a FrameSink with a bounded latest-wins queue and one write in flight.
//
// Lifetime: deleted by the last of two releases, OnDone's and the handler's (which registers the
// sink with the room), so that neither can outlive the other's use of the object. The room
// offers frames under its own mutex; the reactor never calls into the room while holding mu_.
class SmokeServiceImpl::SubscribeReactor final : public grpc::ServerWriteReactor<grpc::ByteBuffer>,
                                                 public FrameSink {
 public:
  SubscribeReactor(ServerMetrics* metrics, size_t queue_frames, std::string peer)
      : metrics_(metrics), queue_frames_(queue_frames), peer_(std::move(peer)) {
    metrics_->subscribers.fetch_add(1, std::memory_order_relaxed);
  }

  // Called once by the handler after setup (successful or not).
  void Attach(std::shared_ptr<Room> room, std::shared_ptr<FrameStream> stream) {
    {
      absl::MutexLock lock(&mu_);
      room_ = std::move(room);
      stream_ = std::move(stream);
    }
    Release();
  }

  void FinishWith(const absl::Status& status) {
    absl::MutexLock lock(&mu_);
    FinishLocked(ToGrpcStatus(status));
  }

  void Offer(std::shared_ptr<const SharedFrame> frame) override {
    absl::MutexLock lock(&mu_);
    if (finishing_) return;
    while (queue_.size() >= queue_frames_) {
      queue_.pop_front();  // latest wins
      CountDropLocked();
    }
    queue_.push_back(std::move(frame));
    if (!writing_) WriteNextLocked();
  }

  void Close(const absl::Status& status) override { FinishWith(status); }

  void OnWriteDone(bool ok) override {
    absl::MutexLock lock(&mu_);
    writing_ = false;
    current_.reset();
    if (ok) {
      ++sent_;
      metrics_->frames_sent.fetch_add(1, std::memory_order_relaxed);
      metrics_->bytes_sent.fetch_add(current_bytes_, std::memory_order_relaxed);
    } else if (!finishing_) {
      // The stream is broken (client gone); nothing more can be written.
      finishing_ = true;
      queue_.clear();
      pending_finish_ = grpc::Status(grpc::StatusCode::UNAVAILABLE, "write failed");
    }
    WriteNextLocked();  // the next frame, or the pending Finish
  }

  void OnCancel() override {
    absl::MutexLock lock(&mu_);
    queue_.clear();
    FinishLocked(grpc::Status::CANCELLED);
  }

  void OnDone() override {
    metrics_->subscribers.fetch_sub(1, std::memory_order_relaxed);
    Release();
  }

 private:
  void Release() {
    if (refs_.fetch_sub(1, std::memory_order_acq_rel) != 1) return;
    std::shared_ptr<Room> room;
    std::shared_ptr<FrameStream> stream;
    uint64_t sent = 0;
    uint64_t dropped = 0;
    {
      absl::MutexLock lock(&mu_);
      room = std::move(room_);
      stream = std::move(stream_);
      sent = sent_;
      dropped = dropped_;
    }
    if (room != nullptr) {
      if (stream != nullptr) room->Unsubscribe(stream.get(), this);
      room->CountDelivery(sent, dropped);
      LogEvent(absl::StrCat("subscriber ", peer_, " left room ", room->id(), ": ", sent,
                            " frames sent, ", dropped, " dropped"));
    }
    delete this;
  }

  void CountDropLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    ++dropped_;
    metrics_->frames_dropped.fetch_add(1, std::memory_order_relaxed);
  }

  void WriteNextLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    while (!finishing_ && !queue_.empty()) {
      std::shared_ptr<const SharedFrame> frame = std::move(queue_.front());
      queue_.pop_front();
      if (!frame->self_contained && (!have_keyframe_ || frame->keyframe_tick != keyframe_tick_)) {
        // Its keyframe was dropped: skip to the next keyframe, which we ask for.
        CountDropLocked();
        if (stream_ != nullptr) stream_->RequestKeyframe();
        continue;
      }
      if (frame->self_contained && frame->tick == frame->keyframe_tick) {
        have_keyframe_ = true;
        keyframe_tick_ = frame->tick;
      }
      // A SubscribeResponse: the shared frame bytes between a small per-subscriber header and
      // trailer.
      const codec::SubscribeEnvelope envelope =
          codec::EncodeSubscribeEnvelope(frame->bytes.size(), frame->tick_time_unix_us, dropped_);
      const grpc::Slice slices[3] = {grpc::Slice(envelope.header), frame->bytes,
                                     grpc::Slice(envelope.trailer)};
      buffer_ = grpc::ByteBuffer(slices, 3);
      current_bytes_ = envelope.header.size() + frame->bytes.size() + envelope.trailer.size();
      current_ = std::move(frame);
      writing_ = true;
      StartWrite(&buffer_);
      return;
    }
    if (pending_finish_.has_value()) {
      Finish(*pending_finish_);
      pending_finish_.reset();
    }
  }

  void FinishLocked(const grpc::Status& status) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (finishing_) return;
    finishing_ = true;
    queue_.clear();
    if (writing_) {
      pending_finish_ = status;  // after the write in flight
    } else {
      Finish(status);
    }
  }

  ServerMetrics* const metrics_;
  const size_t queue_frames_;
  const std::string peer_;
  std::atomic<int> refs_{2};

  absl::Mutex mu_;
  std::shared_ptr<Room> room_ ABSL_GUARDED_BY(mu_);
  std::shared_ptr<FrameStream> stream_ ABSL_GUARDED_BY(mu_);
  std::deque<std::shared_ptr<const SharedFrame>> queue_ ABSL_GUARDED_BY(mu_);
  std::shared_ptr<const SharedFrame> current_ ABSL_GUARDED_BY(mu_);
  grpc::ByteBuffer buffer_ ABSL_GUARDED_BY(mu_);
  size_t current_bytes_ ABSL_GUARDED_BY(mu_) = 0;
  bool writing_ ABSL_GUARDED_BY(mu_) = false;
  bool finishing_ ABSL_GUARDED_BY(mu_) = false;
  std::optional<grpc::Status> pending_finish_ ABSL_GUARDED_BY(mu_);
  bool have_keyframe_ ABSL_GUARDED_BY(mu_) = false;
  uint64_t keyframe_tick_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t sent_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t dropped_ ABSL_GUARDED_BY(mu_) = 0;
};

SmokeServiceImpl::SmokeServiceImpl(RoomRegistry* rooms, const TokenStore* tokens,
                                   ServerMetrics* metrics, Clock* clock)
    : rooms_(rooms),
      tokens_(tokens),
      metrics_(metrics),
      auth_failure_log_(kAuthFailureLogBurst, absl::Seconds(1), clock),
      error_log_(kErrorLogBurst, absl::Seconds(1), clock) {}

void SmokeServiceImpl::LogOutcome(grpc::CallbackServerContext* ctx, absl::string_view method,
                                  absl::string_view room_id, const absl::StatusOr<Caller>& caller,
                                  const absl::Status& status) {
  if (!caller.ok()) {
    // Before authentication nothing of the request is logged, and an anonymous flood costs at
    // most kAuthFailureLogBurst lines a second.
    if (absl::IsUnauthenticated(caller.status()) || absl::IsPermissionDenied(caller.status())) {
      auth_failure_log_.Log(absl::StrCat(method, " by ", ctx->peer(), ": ",
                                         LogSafe(caller.status().ToString(), 256)));
    } else {
      error_log_.Log(absl::StrCat(method, " by ", ctx->peer(), ": ",
                                  LogSafe(caller.status().ToString(), 256)));
    }
    return;
  }
  // A room id that passed validation is [A-Za-z0-9_.-]; any other is shown escaped.
  const std::string room =
      room_id.empty() ? ""
      : ValidateRoomId(room_id).ok() ? absl::StrCat(" ", room_id)
                                     : absl::StrCat(" \"", LogSafe(room_id), "\"");
  const std::string line = absl::StrCat(method, room, " by ", LogSafe(caller->name), ": ",
                                        status.ok() ? "OK" : LogSafe(status.ToString(), 256));
  if (status.ok()) {
    LogEvent(line);
  } else {
    error_log_.Log(line);
  }
}

void SmokeServiceImpl::BeginShutdown() {
  shutting_down_.store(true);
  rooms_->CloseAll(absl::UnavailableError("the server is shutting down"));
}

absl::StatusOr<Caller> SmokeServiceImpl::Admit(grpc::CallbackServerContext* ctx,
                                               Role role) const {
  if (shutting_down_.load()) return absl::UnavailableError("the server is shutting down");
  std::optional<absl::string_view> authorization;
  const auto& metadata = ctx->client_metadata();
  if (auto it = metadata.find("authorization"); it != metadata.end()) {
    authorization = AsAbsl(it->second);
  }
  absl::StatusOr<Caller> caller = tokens_->Authorize(authorization, role);
  if (!caller.ok()) return caller.status();
  if (ctx->IsCancelled()) return absl::CancelledError("the call was cancelled");
  if (ctx->deadline() <= std::chrono::system_clock::now()) {
    return absl::DeadlineExceededError("the call's deadline has passed");
  }
  return caller;
}

template <typename Body>
absl::Status SmokeServiceImpl::Unary(grpc::CallbackServerContext* ctx,
                                                  absl::string_view method,
                                                  absl::string_view room_id, Role role, bool log,
                                                  Body&& body) {
  metrics_->rpcs.fetch_add(1, std::memory_order_relaxed);
  absl::StatusOr<Caller> caller = Admit(ctx, role);
  absl::Status status = caller.ok() ? body(*caller) : caller.status();
  if (!status.ok()) metrics_->rpc_errors.fetch_add(1, std::memory_order_relaxed);
  if (log || !status.ok()) LogOutcome(ctx, method, room_id, caller, status);
  return status;
}

template <typename Request, typename Response>
grpc::ServerUnaryReactor* SmokeServiceImpl::Raw(
    grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* request_bytes,
    grpc::ByteBuffer* response_bytes, absl::string_view method, Role role,
    absl::Status (SmokeServiceImpl::*handle)(grpc::CallbackServerContext*, const Request*,
                                             Response*)) {
  Request request;
  Response response;
  grpc::ByteBuffer copy(*request_bytes);
  absl::Status status;
  if (grpc::SerializationTraits<Request>::Deserialize(&copy, &request).ok()) {
    status = (this->*handle)(ctx, &request, &response);
  } else {
    // Authorised first like any call: an anonymous caller learns nothing of the schema.
    status = Unary(ctx, method, "", role, false, [&](const Caller&) {
      return absl::InvalidArgumentError(absl::StrCat("request: ", request_bytes->Length(),
                                                     " bytes that are not a ",
                                                     Request::descriptor()->full_name()));
    });
  }
  if (status.ok()) {
    bool own_buffer = false;
    if (grpc::Status s =
            grpc::SerializationTraits<Response>::Serialize(response, response_bytes, &own_buffer);
        !s.ok()) {
      status = absl::InternalError(absl::StrCat("response: ", s.error_message()));
    }
  }
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  reactor->Finish(ToGrpcStatus(status));
  return reactor;
}

template <typename Control>
absl::Status SmokeServiceImpl::RoomControl(grpc::CallbackServerContext* ctx,
                                                        absl::string_view method,
                                                        absl::string_view room_id,
                                                        smoke::v1::RoomStatus* response,
                                                        Control&& control) {
  return Unary(ctx, method, room_id, Role::kInstructor, true,
               [&](const Caller&) -> absl::Status {
                 if (absl::Status s = ValidateRoomId(room_id); !s.ok()) return s;
                 absl::StatusOr<std::shared_ptr<Room>> room = rooms_->Find(room_id);
                 if (!room.ok()) return room.status();
                 if (absl::Status s = control(**room); !s.ok()) return s;
                 absl::StatusOr<smoke::v1::RoomStatus> status = (*room)->Status();
                 if (!status.ok()) return status.status();
                 *response = *std::move(status);
                 return absl::OkStatus();
               });
}

absl::Status SmokeServiceImpl::HandleCreateRoom(grpc::CallbackServerContext* ctx,
    const smoke::v1::CreateRoomRequest* request, smoke::v1::RoomInfo* response) {
  return Unary(ctx, "CreateRoom", request->room_id(), Role::kInstructor, true,
               [&](const Caller&) -> absl::Status {
                 absl::StatusOr<smoke::v1::Scenario> scenario =
                     ScenarioFromRequest(*request, rooms_->limits());
                 if (!scenario.ok()) return scenario.status();
                 RoomClockOptions clock;
                 clock.time_scale = request->has_time_scale() ? request->time_scale() : 1.0;
                 clock.start_paused = request->start_paused();
                 absl::StatusOr<std::shared_ptr<Room>> room =
                     rooms_->Create(request->room_id(), *scenario, clock);
                 if (!room.ok()) return room.status();
                 absl::StatusOr<smoke::v1::RoomInfo> info = (*room)->Info();
                 if (!info.ok()) return info.status();
                 LogEvent(absl::StrCat("room ", request->room_id(), " created: scenario \"",
                                       LogSafe(info->scenario_name()), "\", ", info->nx(), "x",
                                       info->ny(), "x", info->nz(), " cells, backend ",
                                       info->backend()));
                 *response = *std::move(info);
                 return absl::OkStatus();
               });
}

absl::Status SmokeServiceImpl::HandleGetRoom(grpc::CallbackServerContext* ctx,
    const smoke::v1::GetRoomRequest* request, smoke::v1::RoomInfo* response) {
  return Unary(ctx, "GetRoom", request->room_id(), Role::kObserver, false,
               [&](const Caller&) -> absl::Status {
    if (absl::Status s = ValidateRoomId(request->room_id()); !s.ok()) return s;
    absl::StatusOr<std::shared_ptr<Room>> room = rooms_->Find(request->room_id());
    if (!room.ok()) return room.status();
    absl::StatusOr<smoke::v1::RoomInfo> info = (*room)->Info();
    if (!info.ok()) return info.status();
    *response = *std::move(info);
    return absl::OkStatus();
  });
}

absl::Status SmokeServiceImpl::HandleListRooms(grpc::CallbackServerContext* ctx,
    const smoke::v1::ListRoomsRequest*, smoke::v1::ListRoomsResponse* response) {
  return Unary(ctx, "ListRooms", "", Role::kObserver, false, [&](const Caller&) -> absl::Status {
    for (const std::shared_ptr<Room>& room : rooms_->List()) {
      absl::StatusOr<smoke::v1::RoomInfo> info = room->Info();
      if (!info.ok()) return info.status();
      *response->add_rooms() = *std::move(info);
    }
    return absl::OkStatus();
  });
}

absl::Status SmokeServiceImpl::HandleDeleteRoom(grpc::CallbackServerContext* ctx,
    const smoke::v1::DeleteRoomRequest* request, smoke::v1::DeleteRoomResponse*) {
  return Unary(ctx, "DeleteRoom", request->room_id(), Role::kInstructor, true,
               [&](const Caller&) -> absl::Status {
                 if (absl::Status s = ValidateRoomId(request->room_id()); !s.ok()) return s;
                 return rooms_->Delete(request->room_id());
               });
}

absl::Status SmokeServiceImpl::HandleIgniteFire(grpc::CallbackServerContext* ctx,
    const smoke::v1::IgniteFireRequest* request, smoke::v1::RoomStatus* response) {
  return RoomControl(ctx, "IgniteFire", request->room_id(), response, [&](Room& room) {
    if (absl::Status s = ValidateName("fire", request->fire()); !s.ok()) return s;
    return room.Control([&](RoomSimulation& sim) { return sim.IgniteFire(request->fire()); });
  });
}

absl::Status SmokeServiceImpl::HandleChangeFire(grpc::CallbackServerContext* ctx,
    const smoke::v1::ChangeFireRequest* request, smoke::v1::RoomStatus* response) {
  return RoomControl(ctx, "ChangeFire", request->room_id(), response, [&](Room& room) {
    if (absl::Status s = ValidateName("fire", request->fire()); !s.ok()) return s;
    if (request->has_hrr_kw()) {
      if (absl::Status s = ValidateRate("hrr_kw", request->hrr_kw()); !s.ok()) return s;
      return room.Control([&](RoomSimulation& sim) {
        return sim.SetFireHrr(request->fire(), request->hrr_kw());
      });
    }
    if (absl::Status s =
            ValidateRate("emission_particles_per_s", request->emission_particles_per_s());
        !s.ok()) {
      return s;
    }
    return room.Control([&](RoomSimulation& sim) {
      return sim.SetFireRate(request->fire(), request->emission_particles_per_s());
    });
  });
}

absl::Status SmokeServiceImpl::HandleExtinguishFire(grpc::CallbackServerContext* ctx,
    const smoke::v1::ExtinguishFireRequest* request, smoke::v1::RoomStatus* response) {
  return RoomControl(ctx, "ExtinguishFire", request->room_id(), response, [&](Room& room) {
    if (absl::Status s = ValidateName("fire", request->fire()); !s.ok()) return s;
    return room.Control([&](RoomSimulation& sim) { return sim.ExtinguishFire(request->fire()); });
  });
}

absl::Status SmokeServiceImpl::HandleSetOpening(grpc::CallbackServerContext* ctx,
    const smoke::v1::SetOpeningRequest* request, smoke::v1::RoomStatus* response) {
  return RoomControl(ctx, "SetOpening", request->room_id(), response, [&](Room& room) {
    if (absl::Status s = ValidateName("opening", request->opening()); !s.ok()) return s;
    return room.Control([&](RoomSimulation& sim) -> absl::Status {
      absl::Status s = sim.SetOpening(request->opening(), request->open());
      if (absl::IsNotFound(s)) {
        return absl::NotFoundError(absl::StrCat("opening: no opening \"", request->opening(),
                                                "\" in room ", request->room_id()));
      }
      return s;
    });
  });
}

absl::Status SmokeServiceImpl::HandlePauseRoom(grpc::CallbackServerContext* ctx,
    const smoke::v1::PauseRoomRequest* request, smoke::v1::RoomStatus* response) {
  return RoomControl(ctx, "PauseRoom", request->room_id(), response, [&](Room& room) {
    room.Pause();
    return absl::OkStatus();
  });
}

absl::Status SmokeServiceImpl::HandleResumeRoom(grpc::CallbackServerContext* ctx,
    const smoke::v1::ResumeRoomRequest* request, smoke::v1::RoomStatus* response) {
  return RoomControl(ctx, "ResumeRoom", request->room_id(), response, [&](Room& room) {
    room.Resume();
    return absl::OkStatus();
  });
}

absl::Status SmokeServiceImpl::HandleSetTimeScale(grpc::CallbackServerContext* ctx,
    const smoke::v1::SetTimeScaleRequest* request, smoke::v1::RoomStatus* response) {
  return RoomControl(ctx, "SetTimeScale", request->room_id(), response, [&](Room& room) {
    if (absl::Status s = ValidateTimeScale("time_scale", request->time_scale(),
                                           rooms_->limits().max_time_scale);
        !s.ok()) {
      return s;
    }
    room.SetTimeScale(request->time_scale());
    return absl::OkStatus();
  });
}

absl::Status SmokeServiceImpl::HandleResetRoom(grpc::CallbackServerContext* ctx,
    const smoke::v1::ResetRoomRequest* request, smoke::v1::RoomStatus* response) {
  return RoomControl(ctx, "ResetRoom", request->room_id(), response,
                     [&](Room& room) { return room.Reset(); });
}

absl::Status SmokeServiceImpl::HandleGetRoomStatus(grpc::CallbackServerContext* ctx,
    const smoke::v1::GetRoomStatusRequest* request, smoke::v1::RoomStatus* response) {
  return Unary(ctx, "GetRoomStatus", request->room_id(), Role::kObserver, false,
               [&](const Caller&) -> absl::Status {
    if (absl::Status s = ValidateRoomId(request->room_id()); !s.ok()) return s;
    absl::StatusOr<std::shared_ptr<Room>> room = rooms_->Find(request->room_id());
    if (!room.ok()) return room.status();
    absl::StatusOr<smoke::v1::RoomStatus> status = (*room)->Status();
    if (!status.ok()) return status.status();
    *response = *std::move(status);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* SmokeServiceImpl::CreateRoom(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return Raw(ctx, request, response, "CreateRoom", Role::kInstructor,
             &SmokeServiceImpl::HandleCreateRoom);
}

grpc::ServerUnaryReactor* SmokeServiceImpl::GetRoom(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return Raw(ctx, request, response, "GetRoom", Role::kObserver,
             &SmokeServiceImpl::HandleGetRoom);
}

grpc::ServerUnaryReactor* SmokeServiceImpl::ListRooms(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return Raw(ctx, request, response, "ListRooms", Role::kObserver,
             &SmokeServiceImpl::HandleListRooms);
}

grpc::ServerUnaryReactor* SmokeServiceImpl::DeleteRoom(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return Raw(ctx, request, response, "DeleteRoom", Role::kInstructor,
             &SmokeServiceImpl::HandleDeleteRoom);
}

grpc::ServerUnaryReactor* SmokeServiceImpl::IgniteFire(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return Raw(ctx, request, response, "IgniteFire", Role::kInstructor,
             &SmokeServiceImpl::HandleIgniteFire);
}

grpc::ServerUnaryReactor* SmokeServiceImpl::ChangeFire(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return Raw(ctx, request, response, "ChangeFire", Role::kInstructor,
             &SmokeServiceImpl::HandleChangeFire);
}

grpc::ServerUnaryReactor* SmokeServiceImpl::ExtinguishFire(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return Raw(ctx, request, response, "ExtinguishFire", Role::kInstructor,
             &SmokeServiceImpl::HandleExtinguishFire);
}

grpc::ServerUnaryReactor* SmokeServiceImpl::SetOpening(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return Raw(ctx, request, response, "SetOpening", Role::kInstructor,
             &SmokeServiceImpl::HandleSetOpening);
}

grpc::ServerUnaryReactor* SmokeServiceImpl::PauseRoom(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return Raw(ctx, request, response, "PauseRoom", Role::kInstructor,
             &SmokeServiceImpl::HandlePauseRoom);
}

grpc::ServerUnaryReactor* SmokeServiceImpl::ResumeRoom(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return Raw(ctx, request, response, "ResumeRoom", Role::kInstructor,
             &SmokeServiceImpl::HandleResumeRoom);
}

grpc::ServerUnaryReactor* SmokeServiceImpl::SetTimeScale(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return Raw(ctx, request, response, "SetTimeScale", Role::kInstructor,
             &SmokeServiceImpl::HandleSetTimeScale);
}

grpc::ServerUnaryReactor* SmokeServiceImpl::ResetRoom(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return Raw(ctx, request, response, "ResetRoom", Role::kInstructor,
             &SmokeServiceImpl::HandleResetRoom);
}

grpc::ServerUnaryReactor* SmokeServiceImpl::GetRoomStatus(grpc::CallbackServerContext* ctx,
                                                   const grpc::ByteBuffer* request,
                                                   grpc::ByteBuffer* response) {
  return Raw(ctx, request, response, "GetRoomStatus", Role::kObserver,
             &SmokeServiceImpl::HandleGetRoomStatus);
}

grpc::ServerWriteReactor<grpc::ByteBuffer>* SmokeServiceImpl::Subscribe(
    grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* request_bytes) {
  metrics_->rpcs.fetch_add(1, std::memory_order_relaxed);
  const ServiceLimits& limits = rooms_->limits();
  auto* reactor = new SubscribeReactor(
      metrics_, static_cast<size_t>(std::max(1, limits.subscriber_queue_frames)), ctx->peer());
  std::shared_ptr<Room> room;
  std::shared_ptr<FrameStream> stream;
  smoke::v1::SubscribeRequest request;
  absl::StatusOr<Caller> caller = Admit(ctx, Role::kObserver);
  absl::Status status = [&]() -> absl::Status {
    if (!caller.ok()) return caller.status();
    grpc::ByteBuffer copy(*request_bytes);
    if (grpc::Status s = grpc::SerializationTraits<smoke::v1::SubscribeRequest>::Deserialize(
            &copy, &request);
        !s.ok()) {
      return absl::InvalidArgumentError("request: not a smoke.v1.SubscribeRequest");
    }
    if (absl::Status s = ValidateRoomId(request.room_id()); !s.ok()) return s;
    absl::StatusOr<std::shared_ptr<Room>> found = rooms_->Find(request.room_id());
    if (!found.ok()) return found.status();
    absl::StatusOr<FrameSetting> setting =
        SettingFromRequest(request, (*found)->dt_s(), (*found)->bounds(), limits);
    if (!setting.ok()) return setting.status();
    setting->owner = caller->name;  // for the frame hub's per-token caps
    if (metrics_->subscribers.load() > limits.max_subscribers) {
      return absl::ResourceExhaustedError(absl::StrCat("the server has its limit of ",
                                                       limits.max_subscribers,
                                                       " subscribers (--max_subscribers)"));
    }
    absl::StatusOr<std::shared_ptr<FrameStream>> subscribed =
        (*found)->Subscribe(*setting, reactor, limits.max_subscribers_per_room);
    if (!subscribed.ok()) return subscribed.status();
    room = *std::move(found);
    stream = *std::move(subscribed);
    LogEvent(absl::StrCat("subscriber ", ctx->peer(), " (", LogSafe(caller->name),
                          ") joined room ", room->id(), ": ", stream->setting().Key()));
    return absl::OkStatus();
  }();
  if (!status.ok()) {
    metrics_->rpc_errors.fetch_add(1, std::memory_order_relaxed);
    LogOutcome(ctx, "Subscribe", request.room_id(), caller, status);
    reactor->FinishWith(status);
  }
  reactor->Attach(std::move(room), std::move(stream));
  return reactor;
}

}  // namespace smoke::service
