#include "client/tools/watch_command.h"

#include <algorithm>
#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/room_replica.h"

namespace smoke::client {
namespace {

constexpr absl::Duration kPoll = absl::Milliseconds(50);

std::string ProbeValues(const smoke::v1::ProbeReading& probe) {
  std::string text;
  for (const smoke::v1::NamedValue& value : probe.values()) {
    absl::StrAppendFormat(&text, " %s=%.4g", value.name(), value.value());
  }
  return text;
}

void PrintTable(const RoomSnapshot* snapshot, const ReplicaStats& stats, absl::Duration elapsed,
                const std::string& room_id, std::FILE* out) {
  std::string text = "\033[H\033[2J";  // home, clear
  absl::StrAppendFormat(&text, "smoke-client watch %s   (%.0f s, Ctrl-C to stop)\n\n", room_id,
                        absl::ToDoubleSeconds(elapsed));
  absl::StrAppendFormat(&text, "  %-22s %s\n", "connection", ConnectionStateName(stats.stream.state));
  absl::StrAppendFormat(&text, "  %-22s %.1f\n", "frames/s", stats.stream.frames_per_s);
  absl::StrAppendFormat(&text, "  %-22s %.1f\n", "kbit/s", stats.stream.kbit_per_s);
  absl::StrAppendFormat(&text, "  %-22s %llu received, %llu decoded, %llu undecodable, %llu "
                        "awaiting keyframe, %llu dropped by the server\n", "frames",
                        static_cast<unsigned long long>(stats.stream.frames),
                        static_cast<unsigned long long>(stats.snapshots),
                        static_cast<unsigned long long>(stats.undecodable),
                        static_cast<unsigned long long>(stats.awaiting_keyframe),
                        static_cast<unsigned long long>(stats.stream.server_dropped_frames));
  absl::StrAppendFormat(&text, "  %-22s %llu\n", "reconnects",
                        static_cast<unsigned long long>(stats.stream.reconnects));
  if (!stats.stream.last_error.ok()) {
    absl::StrAppendFormat(&text, "  %-22s %s\n", "last error", stats.stream.last_error.ToString());
  }
  if (snapshot == nullptr) {
    text += "\n  (no frame decoded yet)\n";
  } else {
    const smoke::v1::FrameMetrics& metrics = snapshot->frame.metrics;
    absl::StrAppendFormat(&text, "  %-22s %.2f s (tick %llu)\n", "sim time",
                          snapshot->frame.time_s,
                          static_cast<unsigned long long>(snapshot->frame.tick));
    absl::StrAppendFormat(&text, "  %-22s %.2f m\n", "layer height", metrics.layer_height_m());
    absl::StrAppendFormat(&text, "  %-22s %lld alive, %lld emitted, %lld exited\n", "particles",
                          static_cast<long long>(metrics.particles().alive()),
                          static_cast<long long>(metrics.particles().emitted()),
                          static_cast<long long>(metrics.particles().exited()));
    for (const smoke::v1::FireReading& fire : metrics.fires()) {
      absl::StrAppendFormat(&text, "  fire %-17s %s, %.1f kW\n", fire.name(),
                            fire.burning() ? "burning" : "out", fire.hrr_kw());
    }
    if (metrics.probes_size() > 0) {
      absl::StrAppendFormat(&text, "\n  %-16s %12s %14s %14s  %s\n", "probe", "visibility_m",
                            "soot_kg_m3", "particles/cell", "other");
      for (const smoke::v1::ProbeReading& probe : metrics.probes()) {
        absl::StrAppendFormat(&text, "  %-16s %12.2f %14.4g %14.2f %s\n", probe.name(),
                              probe.visibility_m(), probe.soot_kg_m3(),
                              probe.particles_per_cell(), ProbeValues(probe));
      }
    }
  }
  std::fputs(text.c_str(), out);
  std::fflush(out);
}

void PrintLine(const RoomSnapshot* snapshot, const ReplicaStats& stats, absl::Duration elapsed,
               std::FILE* out) {
  std::string line = absl::StrFormat(
      "wall_s=%.1f state=%s frames_per_s=%.1f kbit_per_s=%.1f reconnects=%llu",
      absl::ToDoubleSeconds(elapsed), ConnectionStateName(stats.stream.state),
      stats.stream.frames_per_s, stats.stream.kbit_per_s,
      static_cast<unsigned long long>(stats.stream.reconnects));
  if (snapshot != nullptr) {
    const smoke::v1::FrameMetrics& metrics = snapshot->frame.metrics;
    absl::StrAppendFormat(&line, " sim_time_s=%.2f layer_height_m=%.2f alive=%lld",
                          snapshot->frame.time_s, metrics.layer_height_m(),
                          static_cast<long long>(metrics.particles().alive()));
    for (const smoke::v1::ProbeReading& probe : metrics.probes()) {
      absl::StrAppendFormat(&line, " %s.visibility_m=%.2f %s.soot_kg_m3=%.4g", probe.name(),
                            probe.visibility_m(), probe.name(), probe.soot_kg_m3());
    }
  }
  line += "\n";
  std::fputs(line.c_str(), out);
  std::fflush(out);
}

}  // namespace

absl::Status RunWatch(const Connection& connection, const WatchOptions& options,
                      const std::atomic<bool>& interrupted, std::FILE* out) {
  RoomReplicaOptions replica_options;
  replica_options.subscription.request = options.request;
  replica_options.subscription.reconnect = options.reconnect;
  absl::StatusOr<std::unique_ptr<RoomReplica>> replica =
      RoomReplica::Start(connection, replica_options);
  if (!replica.ok()) return replica.status();

  const absl::Time start = absl::Now();
  const absl::Time end = options.duration > absl::ZeroDuration() ? start + options.duration
                                                                  : absl::InfiniteFuture();
  absl::Time next_refresh = start + options.refresh;
  absl::Status status;
  while (!interrupted.load()) {
    const absl::Time now = absl::Now();
    if (now >= end) break;
    // A stopped replica reports its permanent error; a running one answers DeadlineExceeded.
    if (absl::Status stopped = (*replica)->Wait(std::min(kPoll, next_refresh - now));
        !absl::IsDeadlineExceeded(stopped)) {
      status = stopped;
      break;
    }
    if (absl::Now() < next_refresh) continue;
    next_refresh += options.refresh;
    std::shared_ptr<const RoomSnapshot> snapshot = (*replica)->Snapshot();
    const ReplicaStats stats = (*replica)->Stats();
    if (options.terminal) {
      PrintTable(snapshot.get(), stats, absl::Now() - start, options.request.room_id(), out);
    } else {
      PrintLine(snapshot.get(), stats, absl::Now() - start, out);
    }
  }
  const ReplicaStats stats = (*replica)->Stats();
  (*replica)->Stop();
  std::fprintf(out, "watched %.1f s: %llu frames, %llu decoded, %llu reconnects\n",
               absl::ToDoubleSeconds(absl::Now() - start),
               static_cast<unsigned long long>(stats.stream.frames),
               static_cast<unsigned long long>(stats.snapshots),
               static_cast<unsigned long long>(stats.stream.reconnects));
  return status;
}

}  // namespace smoke::client
