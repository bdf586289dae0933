// ScenarioPlayer: plays a scenario against a smoke-server room and reports its progress.
//
// Two modes (PlaybackMode):
//   * kClient: the room is created from the scenario without its events (CreateRoomRequest with
//     the scenario's room, settings, fires and probes), paused; the events due at t = 0 are
//     applied, the room is resumed, and each later event is issued as its RPC (IgniteFire,
//     ChangeFire, ExtinguishFire, SetOpening) once GetRoomStatus shows the room's simulated time
//     at or past the event's time. Each event is issued exactly once, in file order; a room
//     applies a control before its next step, so an event takes effect at the sim time of the
//     status the RPC returns (>= its time; later by the poll interval times the time scale).
//   * kServer: the whole scenario, events included, is handed to the server, which plays it on
//     simulated time inside the room's steps; the player only follows the room and reports when
//     each event's time has passed.
// In both modes a progress row (sim time, layer height, particles, total HRR, visibility at each
// head-height probe) is written every `progress_every_s` simulated seconds, and playback stops
// once the room reaches `duration_s` of simulated time. `delete_room` deletes the room at the end
// (also after an error, once the room exists).
//
//   ScenarioPlayer player(connection, scenario, options, stdout);
//   absl::StatusOr<PlaybackReport> report = player.Run();
//
// Errors: a gRPC failure is returned as the absl::Status of the same code (the codes map one to
// one), its message "<Rpc>: <server message>" (e.g. "CreateRoom: failed to connect to all
// addresses"); InvalidArgument for options that cannot work (empty or invalid room id,
// non-positive duration or progress interval, a time scale that is not finite and > 0);
// DeadlineExceeded when the room's simulated time stops advancing for `stall_timeout` while it
// is not paused; Cancelled once `stop` reads true. Nothing is retried: an event RPC that fails ends the playback, so no event is
// ever issued twice.
//
// Ownership and thread-safety: the player copies the scenario and the Connection (which shares
// its channel); `out` must outlive Run(). One Run() per player; not thread-safe.
#ifndef SMOKE_CLIENT_SCENARIO_PLAYER_H_
#define SMOKE_CLIENT_SCENARIO_PLAYER_H_

#include <atomic>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/connection.h"
#include "server/clock/clock.h"
#include "grpcpp/grpcpp.h"
#include "smoke/v1/scenario.pb.h"
#include "smoke/v1/service.pb.h"

namespace smoke::client {

enum class PlaybackMode { kClient, kServer };

struct PlaybackOptions {
  std::string room_id;                // [A-Za-z0-9_.-]{1,64}; see DefaultRoomId()
  PlaybackMode mode = PlaybackMode::kClient;
  std::optional<double> time_scale;   // unset: the server's default (real time)
  double duration_s = 0.0;            // simulated seconds to follow; > 0 (DefaultDurationS())
  double progress_every_s = 5.0;      // simulated seconds between progress rows; > 0
  bool delete_room = false;           // DeleteRoom at the end
  absl::Duration rpc_deadline = absl::Seconds(10);  // per unary call
  absl::Duration stall_timeout = absl::Seconds(60);  // sim time frozen (not paused) this long
  absl::Duration max_poll_interval = absl::Milliseconds(200);  // wall time between polls, at most
  // When set, polled between calls: once true, playback stops with Cancelled (the room is still
  // deleted with delete_room). For a signal handler; must outlive Run().
  const std::atomic<bool>* stop = nullptr;
  // Paces the polls and measures stall_timeout; borrowed, must outlive Run(). The RPC deadlines
  // are gRPC's (real time).
  Clock* clock = RealClock();
};

// One scenario event as played.
struct PlayedEvent {
  int index = 0;           // in Scenario.events
  double due_s = 0.0;      // the event's time_s
  double applied_s = 0.0;  // sim time it took effect (kClient) or was first seen passed (kServer)
};

struct PlaybackReport {
  smoke::v1::RoomInfo room;          // as CreateRoom returned it
  std::vector<PlayedEvent> events;   // in the order played (file order)
  smoke::v1::RoomStatus last_status; // the last status read
  bool deleted = false;
};

// The default room id: the scenario's name with every character outside [A-Za-z0-9_.-]
// replaced by '-', cut to 64 characters; "scenario" when the name is empty.
std::string DefaultRoomId(const smoke::v1::Scenario& scenario);

// The default playback length: the last event's time + 60 s (60 s without events).
double DefaultDurationS(const smoke::v1::Scenario& scenario);

// One line for an event: "ignite pan", "change pan hrr_kw=500", "extinguish pan decay_s=30",
// "open door", "close door".
std::string DescribeEvent(const smoke::v1::Event& event);

// OK, or InvalidArgument naming the option ("room: must match ...", "duration_s: ...").
absl::Status ValidatePlaybackOptions(const PlaybackOptions& options);

class ScenarioPlayer {
 public:
  ScenarioPlayer(Connection connection, smoke::v1::Scenario scenario, PlaybackOptions options,
                 std::FILE* out);

  absl::StatusOr<PlaybackReport> Run();

 private:
  absl::Status CreateRoom(PlaybackReport& report);
  absl::Status Follow(PlaybackReport& report);
  absl::StatusOr<smoke::v1::RoomStatus> GetStatus();
  absl::StatusOr<smoke::v1::RoomStatus> Resume();
  // Issues event `index` as its RPC (kClient) and returns the room's status after it.
  absl::StatusOr<smoke::v1::RoomStatus> Apply(int index);
  absl::Status DeleteRoom();
  void PrintHeader(const smoke::v1::RoomInfo& room);
  void PrintRow(const smoke::v1::RoomStatus& status);
  void PrintEvent(const PlayedEvent& played);

  Connection connection_;
  std::unique_ptr<smoke::v1::SmokeService::Stub> stub_;
  smoke::v1::Scenario scenario_;
  PlaybackOptions options_;
  std::FILE* out_;
  std::vector<std::string> head_probes_;  // probes whose visibility the table shows
};

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_SCENARIO_PLAYER_H_
