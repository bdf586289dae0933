#include "client/scenario_player.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace smoke::client {
namespace {

namespace v1 = smoke::v1;

// Probes between these heights are "head height" for the progress table (a standing adult's
// eyes are at 1.5 to 1.8 m; the FDS reference devices are at 1.8 m).
constexpr double kHeadMinM = 1.0;
constexpr double kHeadMaxM = 2.2;
constexpr size_t kMaxRoomIdLength = 64;

bool IsRoomIdChar(char c) {
  return absl::ascii_isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
}

double TotalHrrKw(const v1::RoomStatus& status) {
  double total = 0.0;
  for (const v1::FireReading& fire : status.fires()) total += fire.hrr_kw();
  return total;
}

}  // namespace

std::string DefaultRoomId(const v1::Scenario& scenario) {
  std::string id = scenario.name().substr(0, kMaxRoomIdLength);
  for (char& c : id) {
    if (!IsRoomIdChar(c)) c = '-';
  }
  return id.empty() ? std::string("scenario") : id;
}

double DefaultDurationS(const v1::Scenario& scenario) {
  double last = 0.0;
  for (const v1::Event& event : scenario.events()) last = std::max(last, event.time_s());
  return last + 60.0;
}

std::string DescribeEvent(const v1::Event& event) {
  switch (event.action_case()) {
    case v1::Event::kIgniteFire:
      return absl::StrCat("ignite ", event.ignite_fire().fire());
    case v1::Event::kChangeFire: {
      const v1::ChangeFire& change = event.change_fire();
      if (change.has_hrr_kw()) {
        return absl::StrCat("change ", change.fire(), " hrr_kw=", change.hrr_kw());
      }
      return absl::StrCat("change ", change.fire(),
                          " emission_particles_per_s=", change.emission_particles_per_s());
    }
    case v1::Event::kExtinguishFire: {
      const v1::ExtinguishFire& extinguish = event.extinguish_fire();
      if (extinguish.has_decay_s()) {
        return absl::StrCat("extinguish ", extinguish.fire(), " decay_s=", extinguish.decay_s());
      }
      return absl::StrCat("extinguish ", extinguish.fire());
    }
    case v1::Event::kSetOpening:
      return absl::StrCat(event.set_opening().open() ? "open " : "close ",
                          event.set_opening().opening());
    case v1::Event::ACTION_NOT_SET:
      break;
  }
  return "no action";
}

ScenarioPlayer::ScenarioPlayer(Connection connection, v1::Scenario scenario,
                               PlaybackOptions options, std::FILE* out)
    : connection_(std::move(connection)),
      stub_(connection_.Stub()),
      scenario_(std::move(scenario)),
      options_(std::move(options)),
      out_(out) {
  for (const v1::Probe& probe : scenario_.probes()) {
    const double y = probe.position_m().y();
    if (y >= kHeadMinM && y <= kHeadMaxM) head_probes_.push_back(probe.name());
  }
}

absl::Status ValidatePlaybackOptions(const PlaybackOptions& options) {
  const std::string& id = options.room_id;
  if (id.empty() || id.size() > kMaxRoomIdLength ||
      !std::all_of(id.begin(), id.end(), IsRoomIdChar)) {
    return absl::InvalidArgumentError(
        absl::StrCat("room: must match [A-Za-z0-9_.-]{1,64}, got \"", id, "\""));
  }
  if (!std::isfinite(options.duration_s) || options.duration_s <= 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("duration_s: must be finite and > 0, got ", options.duration_s));
  }
  if (!std::isfinite(options.progress_every_s) || options.progress_every_s <= 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("progress_every_s: must be finite and > 0, got ", options.progress_every_s));
  }
  if (options.time_scale.has_value() &&
      (!std::isfinite(*options.time_scale) || *options.time_scale <= 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("time_scale: must be finite and > 0, got ", *options.time_scale));
  }
  return absl::OkStatus();
}

absl::StatusOr<PlaybackReport> ScenarioPlayer::Run() {
  if (absl::Status status = ValidatePlaybackOptions(options_); !status.ok()) return status;
  PlaybackReport report;
  if (absl::Status status = CreateRoom(report); !status.ok()) return status;
  absl::Status followed = Follow(report);
  if (options_.delete_room) {
    absl::Status deleted = DeleteRoom();
    if (deleted.ok()) {
      report.deleted = true;
      absl::FPrintF(out_, "deleted room %s\n", options_.room_id);
    } else if (followed.ok()) {
      followed = deleted;
    }
  } else {
    absl::FPrintF(out_, "room %s left on the server (--delete removes it)\n", options_.room_id);
  }
  std::fflush(out_);
  if (!followed.ok()) return followed;
  return report;
}

absl::Status ScenarioPlayer::CreateRoom(PlaybackReport& report) {
  v1::CreateRoomRequest request;
  request.set_room_id(options_.room_id);
  *request.mutable_scenario() = scenario_;
  if (options_.mode == PlaybackMode::kClient) {
    // The client issues the events; the room starts paused so that those due at t = 0 apply
    // before the first step.
    request.mutable_scenario()->clear_events();
    request.set_start_paused(true);
  }
  if (options_.time_scale.has_value()) request.set_time_scale(*options_.time_scale);
  auto context = connection_.NewContext(options_.rpc_deadline);
  const grpc::Status status = stub_->CreateRoom(context.get(), request, &report.room);
  if (!status.ok()) return FromGrpcStatus(status, "CreateRoom");
  PrintHeader(report.room);
  return absl::OkStatus();
}

absl::Status ScenarioPlayer::Follow(PlaybackReport& report) {
  const int event_count = scenario_.events_size();
  int next_event = 0;
  v1::RoomStatus status = report.room.status();
  if (options_.mode == PlaybackMode::kClient) {
    while (next_event < event_count && scenario_.events(next_event).time_s() <= 0.0) {
      absl::StatusOr<v1::RoomStatus> after = Apply(next_event);
      if (!after.ok()) return after.status();
      PlayedEvent played{next_event, 0.0, after->sim_time_s()};
      report.events.push_back(played);
      PrintEvent(played);
      ++next_event;
    }
    absl::StatusOr<v1::RoomStatus> resumed = Resume();
    if (!resumed.ok()) return resumed.status();
    status = *resumed;
  }
  PrintRow(status);
  double next_row_s = options_.progress_every_s;
  double last_sim_s = status.sim_time_s();
  Clock* const clock = options_.clock;
  absl::Time last_advance = clock->Now();
  while (true) {
    if (options_.stop != nullptr && options_.stop->load()) {
      return absl::CancelledError(absl::StrFormat("interrupted at sim time %.2f s", last_sim_s));
    }
    absl::StatusOr<v1::RoomStatus> polled = GetStatus();
    if (!polled.ok()) return polled.status();
    status = *std::move(polled);
    report.last_status = status;
    const double now_s = status.sim_time_s();
    while (next_event < event_count && scenario_.events(next_event).time_s() <= now_s) {
      PlayedEvent played{next_event, scenario_.events(next_event).time_s(), now_s};
      if (options_.mode == PlaybackMode::kClient) {
        absl::StatusOr<v1::RoomStatus> after = Apply(next_event);
        if (!after.ok()) return after.status();
        played.applied_s = after->sim_time_s();
      }
      report.events.push_back(played);
      PrintEvent(played);
      ++next_event;
    }
    if (now_s >= options_.duration_s) {
      PrintRow(status);
      return absl::OkStatus();
    }
    if (now_s >= next_row_s) {
      PrintRow(status);
      while (next_row_s <= now_s) next_row_s += options_.progress_every_s;
    }
    if (now_s > last_sim_s || status.paused()) {
      last_sim_s = now_s;
      last_advance = clock->Now();
    } else if (clock->Now() - last_advance > options_.stall_timeout) {
      return absl::DeadlineExceededError(absl::StrFormat(
          "room %s: simulated time stuck at %.3f s for %s while not paused", options_.room_id,
          now_s, absl::FormatDuration(options_.stall_timeout)));
    }
    // Sleep towards the next thing due (event, row, end) at the room's pace: 80 % of the way,
    // so that a late wake-up (a loaded machine) does not overshoot and the polls close in.
    double target_s = std::min(next_row_s, options_.duration_s);
    if (next_event < event_count) {
      target_s = std::min(target_s, scenario_.events(next_event).time_s());
    }
    const double scale = status.time_scale() > 0.0 ? status.time_scale() : 1.0;
    absl::Duration wait = absl::Seconds(0.8 * std::max(0.0, target_s - now_s) / scale);
    wait = std::clamp(wait, absl::Milliseconds(1), options_.max_poll_interval);
    clock->SleepFor(wait);
  }
}

absl::StatusOr<v1::RoomStatus> ScenarioPlayer::GetStatus() {
  v1::GetRoomStatusRequest request;
  request.set_room_id(options_.room_id);
  v1::RoomStatus status;
  auto context = connection_.NewContext(options_.rpc_deadline);
  const grpc::Status rpc = stub_->GetRoomStatus(context.get(), request, &status);
  if (!rpc.ok()) return FromGrpcStatus(rpc, "GetRoomStatus");
  return status;
}

absl::StatusOr<v1::RoomStatus> ScenarioPlayer::Resume() {
  v1::ResumeRoomRequest request;
  request.set_room_id(options_.room_id);
  v1::RoomStatus status;
  auto context = connection_.NewContext(options_.rpc_deadline);
  const grpc::Status rpc = stub_->ResumeRoom(context.get(), request, &status);
  if (!rpc.ok()) return FromGrpcStatus(rpc, "ResumeRoom");
  return status;
}

absl::StatusOr<v1::RoomStatus> ScenarioPlayer::Apply(int index) {
  const v1::Event& event = scenario_.events(index);
  const std::string& room = options_.room_id;
  v1::RoomStatus status;
  auto context = connection_.NewContext(options_.rpc_deadline);
  grpc::Status rpc;
  std::string name;
  switch (event.action_case()) {
    case v1::Event::kIgniteFire: {
      v1::IgniteFireRequest request;
      request.set_room_id(room);
      request.set_fire(event.ignite_fire().fire());
      name = "IgniteFire";
      rpc = stub_->IgniteFire(context.get(), request, &status);
      break;
    }
    case v1::Event::kChangeFire: {
      v1::ChangeFireRequest request;
      request.set_room_id(room);
      request.set_fire(event.change_fire().fire());
      request.set_emission_particles_per_s(event.change_fire().emission_particles_per_s());
      if (event.change_fire().has_hrr_kw()) request.set_hrr_kw(event.change_fire().hrr_kw());
      name = "ChangeFire";
      rpc = stub_->ChangeFire(context.get(), request, &status);
      break;
    }
    case v1::Event::kExtinguishFire: {
      // The RPC has no decay override: the fire's own extinguish_decay_s applies. A decay_s
      // in the event is reported, not silently dropped.
      if (event.extinguish_fire().has_decay_s()) {
        absl::FPrintF(out_,
                      "note: events[%d] decay_s=%g cannot be sent over RPC; the fire's "
                      "extinguish_decay_s applies (use --server_side to honour it)\n",
                      index, event.extinguish_fire().decay_s());
      }
      v1::ExtinguishFireRequest request;
      request.set_room_id(room);
      request.set_fire(event.extinguish_fire().fire());
      name = "ExtinguishFire";
      rpc = stub_->ExtinguishFire(context.get(), request, &status);
      break;
    }
    case v1::Event::kSetOpening: {
      v1::SetOpeningRequest request;
      request.set_room_id(room);
      request.set_opening(event.set_opening().opening());
      request.set_open(event.set_opening().open());
      name = "SetOpening";
      rpc = stub_->SetOpening(context.get(), request, &status);
      break;
    }
    case v1::Event::ACTION_NOT_SET:
      return absl::InvalidArgumentError(absl::StrCat("events[", index, "]: no action"));
  }
  if (!rpc.ok()) return FromGrpcStatus(rpc, absl::StrCat(name, " (events[", index, "])"));
  return status;
}

absl::Status ScenarioPlayer::DeleteRoom() {
  v1::DeleteRoomRequest request;
  request.set_room_id(options_.room_id);
  v1::DeleteRoomResponse response;
  auto context = connection_.NewContext(options_.rpc_deadline);
  return FromGrpcStatus(stub_->DeleteRoom(context.get(), request, &response), "DeleteRoom");
}

void ScenarioPlayer::PrintHeader(const v1::RoomInfo& room) {
  absl::FPrintF(out_,
                "room %s: scenario \"%s\", %g x %g x %g m, %u x %u x %u cells of %g m, backend %s, "
                "time scale %g, %s playback to %g s\n",
                room.room_id(), room.scenario_name(), room.size_m().x(), room.size_m().y(),
                room.size_m().z(), room.nx(), room.ny(), room.nz(), room.cell_size_m(),
                room.backend(), room.status().time_scale(),
                options_.mode == PlaybackMode::kClient ? "client-side" : "server-side",
                options_.duration_s);
  std::string header =
      absl::StrFormat("%9s %9s %10s %9s", "sim_s", "layer_m", "particles", "hrr_kw");
  for (const std::string& probe : head_probes_) {
    absl::StrAppend(&header, absl::StrFormat(" %14s", "vis_" + probe));
  }
  absl::FPrintF(out_, "%s\n", header);
  std::fflush(out_);
}

void ScenarioPlayer::PrintRow(const v1::RoomStatus& status) {
  std::string row = absl::StrFormat("%9.2f %9.2f %10d %9.1f", status.sim_time_s(),
                                    status.layer_height_m(), status.particles().alive(),
                                    TotalHrrKw(status));
  for (const std::string& name : head_probes_) {
    const auto it = std::find_if(status.probes().begin(), status.probes().end(),
                                 [&name](const v1::ProbeReading& p) { return p.name() == name; });
    if (it == status.probes().end()) {
      absl::StrAppend(&row, absl::StrFormat(" %14s", "-"));
    } else {
      absl::StrAppend(&row, absl::StrFormat(" %14.1f", it->visibility_m()));
    }
  }
  absl::FPrintF(out_, "%s\n", row);
  std::fflush(out_);
}

void ScenarioPlayer::PrintEvent(const PlayedEvent& played) {
  absl::FPrintF(out_, "event %d at %.2f s: %s, %s at sim time %.2f s\n", played.index,
                played.due_s, DescribeEvent(scenario_.events(played.index)),
                options_.mode == PlaybackMode::kClient ? "applied" : "passed on the server",
                played.applied_s);
  std::fflush(out_);
}

}  // namespace smoke::client
