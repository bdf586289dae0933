#include "client/tools/control_command.h"

#include <cmath>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/time.h"
#include "smoke/v1/service.grpc.pb.h"

namespace smoke::client {
namespace {

// The actions: name, the arguments after it.
struct Action {
  const char* name;
  const char* args;
  size_t count;  // positional arguments
};

constexpr Action kActions[] = {
    {"rooms", "", 0},
    {"status", "ROOM", 1},
    {"pause", "ROOM", 1},
    {"resume", "ROOM", 1},
    {"reset", "ROOM", 1},
    {"delete", "ROOM", 1},
    {"timescale", "ROOM FACTOR", 2},
    {"ignite", "ROOM FIRE", 2},
    {"extinguish", "ROOM FIRE", 2},
    {"hrr", "ROOM FIRE KW", 3},
    {"open", "ROOM OPENING", 2},
    {"close", "ROOM OPENING", 2},
};

const Action* FindAction(const std::string& name) {
  for (const Action& a : kActions) {
    if (name == a.name) return &a;
  }
  return nullptr;
}

constexpr absl::Duration kDeadline = absl::Seconds(10);

std::string OnOff(bool on) { return on ? "yes" : "no"; }

// One line for a room: what an instructor checks first.
std::string StatusLine(const smoke::v1::RoomStatus& s) {
  std::string fires;
  for (const smoke::v1::FireReading& f : s.fires()) {
    absl::StrAppend(&fires, fires.empty() ? "" : ", ", f.name(), f.burning() ? " burning" : " out");
    if (f.burning() && f.hrr_kw() > 0.0) absl::StrAppendFormat(&fires, " %.0f kW", f.hrr_kw());
  }
  std::string openings;
  for (const smoke::v1::OpeningState& o : s.openings()) {
    absl::StrAppend(&openings, openings.empty() ? "" : ", ", o.name(), o.open() ? " open" : " shut");
  }
  return absl::StrFormat(
      "%s: t %.1f s, paused %s, x%g, layer %.2f m, %d particles; fires: %s; openings: %s",
      s.room_id(), s.sim_time_s(), OnOff(s.paused()), s.time_scale(), s.layer_height_m(),
      s.particles().alive(), fires.empty() ? "none" : fires,
      openings.empty() ? "none" : openings);
}

absl::Status PrintRooms(const Connection& connection, std::FILE* out) {
  smoke::v1::ListRoomsResponse list;
  const grpc::Status got =
      connection.Stub()->ListRooms(connection.NewContext(kDeadline).get(), {}, &list);
  if (!got.ok()) return FromGrpcStatus(got, "ListRooms");
  if (list.rooms_size() == 0) std::fprintf(out, "no rooms\n");
  for (const smoke::v1::RoomInfo& room : list.rooms()) {
    std::fprintf(out, "%s (scenario %s, %s, %ux%ux%u cells of %g m)\n",
                 StatusLine(room.status()).c_str(), room.scenario_name().c_str(),
                 room.backend().c_str(), room.nx(), room.ny(), room.nz(), room.cell_size_m());
  }
  return absl::OkStatus();
}

// The RPCs that answer with the room's status.
absl::Status CallForStatus(const Connection& connection, const ControlRequest& r,
                           smoke::v1::RoomStatus* status) {
  auto stub = connection.Stub();
  auto context = connection.NewContext(kDeadline);
  grpc::Status got;
  const std::string& a = r.action;
  if (a == "status") {
    smoke::v1::GetRoomStatusRequest q;
    q.set_room_id(r.room_id);
    got = stub->GetRoomStatus(context.get(), q, status);
  } else if (a == "pause") {
    smoke::v1::PauseRoomRequest q;
    q.set_room_id(r.room_id);
    got = stub->PauseRoom(context.get(), q, status);
  } else if (a == "resume") {
    smoke::v1::ResumeRoomRequest q;
    q.set_room_id(r.room_id);
    got = stub->ResumeRoom(context.get(), q, status);
  } else if (a == "reset") {
    smoke::v1::ResetRoomRequest q;
    q.set_room_id(r.room_id);
    got = stub->ResetRoom(context.get(), q, status);
  } else if (a == "timescale") {
    smoke::v1::SetTimeScaleRequest q;
    q.set_room_id(r.room_id);
    q.set_time_scale(r.value);
    got = stub->SetTimeScale(context.get(), q, status);
  } else if (a == "ignite") {
    smoke::v1::IgniteFireRequest q;
    q.set_room_id(r.room_id);
    q.set_fire(r.target);
    got = stub->IgniteFire(context.get(), q, status);
  } else if (a == "extinguish") {
    smoke::v1::ExtinguishFireRequest q;
    q.set_room_id(r.room_id);
    q.set_fire(r.target);
    got = stub->ExtinguishFire(context.get(), q, status);
  } else if (a == "hrr") {
    smoke::v1::ChangeFireRequest q;
    q.set_room_id(r.room_id);
    q.set_fire(r.target);
    q.set_hrr_kw(r.value);
    got = stub->ChangeFire(context.get(), q, status);
  } else {  // open, close
    smoke::v1::SetOpeningRequest q;
    q.set_room_id(r.room_id);
    q.set_opening(r.target);
    q.set_open(a == "open");
    got = stub->SetOpening(context.get(), q, status);
  }
  return got.ok() ? absl::OkStatus() : FromGrpcStatus(got);
}

}  // namespace

const std::vector<std::string>& ControlActions() {
  static const std::vector<std::string>* const lines = [] {
    auto* out = new std::vector<std::string>;
    for (const Action& a : kActions) out->push_back(absl::StrCat(a.name, a.count ? " " : "", a.args));
    return out;
  }();
  return *lines;
}

bool IsControlAction(const std::string& action) { return FindAction(action) != nullptr; }

absl::Status ParseControl(const std::string& action, const std::vector<std::string>& args,
                          ControlRequest* out) {
  const Action* a = FindAction(action);
  if (a == nullptr) return absl::InvalidArgumentError(absl::StrCat("unknown action ", action));
  if (args.size() != a->count) {
    return absl::InvalidArgumentError(absl::StrCat(
        "needs ", a->count == 0 ? "no arguments" : a->args, ", got ", args.size(),
        args.empty() ? "" : absl::StrCat(" (", absl::StrJoin(args, " "), ")")));
  }
  *out = ControlRequest();
  out->action = action;
  if (a->count >= 1) out->room_id = args[0];
  if (action == "timescale" || action == "hrr") {
    const std::string& text = args.back();
    if (!absl::SimpleAtod(text, &out->value) || !std::isfinite(out->value)) {
      return absl::InvalidArgumentError(absl::StrCat("not a number: \"", text, "\""));
    }
    if (action == "hrr") out->target = args[1];
  } else if (a->count == 2) {
    out->target = args[1];
  }
  return absl::OkStatus();
}

absl::Status RunControl(const Connection& connection, const ControlRequest& request,
                        std::FILE* out) {
  if (request.action == "rooms") return PrintRooms(connection, out);
  if (request.action == "delete") {
    smoke::v1::DeleteRoomRequest q;
    q.set_room_id(request.room_id);
    smoke::v1::DeleteRoomResponse deleted;
    const grpc::Status got =
        connection.Stub()->DeleteRoom(connection.NewContext(kDeadline).get(), q, &deleted);
    if (!got.ok()) return FromGrpcStatus(got, "DeleteRoom");
    std::fprintf(out, "deleted %s\n", request.room_id.c_str());
    return absl::OkStatus();
  }
  smoke::v1::RoomStatus status;
  if (absl::Status st = CallForStatus(connection, request, &status); !st.ok()) return st;
  std::fprintf(out, "%s\n", StatusLine(status).c_str());
  return absl::OkStatus();
}

}  // namespace smoke::client
