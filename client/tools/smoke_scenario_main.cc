// smoke-scenario: checks scenario files and plays a scenario against a smoke-server. The work is
// in client/scenario_check.h and client/scenario_player.h; this file parses the command line
// and maps errors to exit codes.
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/reflection.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "client/scenario_check.h"
#include "client/scenario_player.h"
#include "client/scenario_preview.h"
#include "client/tools/connection_flags.h"

ABSL_FLAG(std::string, preview, "",
          "check: write DIR/<stem>-plan.png and DIR/<stem>-section.png (the cell map) for each "
          "valid FILE; DIR is created if missing");
ABSL_FLAG(std::string, room, "", "run: room id on the server (default: the scenario's name)");
ABSL_FLAG(double, time_scale, 0.0,
          "run: simulated seconds per wall second, (0, the server's max]; 0: the server's default "
          "(real time)");
ABSL_FLAG(bool, server_side, false,
          "run: hand the whole scenario, events included, to the server and follow it (else "
          "this client issues the events as RPCs)");
ABSL_FLAG(double, duration_s, 0.0,
          "run: simulated seconds to follow; 0: the last event's time + 60 s");
ABSL_FLAG(double, progress_every_s, 5.0, "run: simulated seconds between progress rows");
ABSL_FLAG(bool, delete, false, "run: delete the room at the end (also after an error)");

namespace {

constexpr int kExitOk = 0;
constexpr int kExitInvalidScenario = 1;
constexpr int kExitPreview = 1;  // a --preview image that cannot be written
constexpr int kExitUsage = 2;
constexpr int kExitServer = 3;
constexpr int kExitInterrupted = 130;  // 128 + SIGINT, as a shell reports it

// Set by SIGINT / SIGTERM; the player polls it and stops (deleting the room with --delete).
std::atomic<bool> g_stop{false};
extern "C" void OnStopSignal(int) { g_stop.store(true); }

constexpr char kUsage[] = R"(checks smoke scenario files and plays them against a smoke-server.

Usage:
  smoke-scenario check FILE... [--preview DIR]
  smoke-scenario run FILE [--server HOST:PORT] [--insecure | --tls_ca_file PEM ...]
                 [--token_file FILE] [--room ID] [--time_scale X] [--server_side]
                 [--duration_s T] [--progress_every_s S] [--delete]

check  loads and validates each FILE with the server's loader and validator and prints every
       problem as FILE:LINE:COL: message (parse errors, all of them) or FILE: field.path: message
       (the first validation error), else one summary line per file (room size, cells, fires,
       openings, events, default duration) and a line FILE: warning: field.path: message for
       what a valid scenario may not mean (a space of a building that no fire burns in and no
       internal opening or shared face joins to one with a fire). With --preview DIR it also writes, for each valid
       FILE, DIR/<stem>-plan.png (a horizontal slice of the cell map at 1.5 m, or mid-height in a
       lower room, x right, z down) and DIR/<stem>-section.png (a vertical slice at the room's
       middle z, x right, y up), printing a line per image: preview: PATH (W x H px, slice).
       Walls are dark grey, each space a light colour, open internal openings orange, closed
       openings red, open openings to the outside green, fires red, probes blue. DIR is created
       if missing.
run    creates room ID (default: the scenario's name) from FILE and follows it to --duration_s
       of simulated time. Without --server_side the room gets the scenario without its events
       and this tool issues each event (IgniteFire, ChangeFire, ExtinguishFire, SetOpening) once,
       in order, when GetRoomStatus shows the room's time at or past the event's time, printing
       "event N at T s: ..., applied at sim time T' s". With --server_side the server plays the
       events itself. Either way a progress table (sim time, layer height, particles, total HRR
       and the visibility at each probe between 1.0 and 2.2 m high) is printed every
       --progress_every_s simulated seconds. The token comes from --token_file or $SMOKE_TOKEN.

Example:
  smoke-scenario check scenarios/*.textproto
  smoke-scenario check scenarios/flat.textproto --preview out/preview
  smoke-scenario run scenarios/kitchen-fire.textproto --server 127.0.0.1:50051 --insecure \
      --time_scale 10 --delete

Exit status: 0 success; 1 a scenario file that does not load or validate, or a --preview
directory or image that cannot be written (the path and the reason on stderr); 2 a usage error
(no or unknown command, wrong arguments, an unknown flag or a bad flag value); 3 a server or
connection error (printed with its gRPC code and message, e.g. UNAVAILABLE, UNAUTHENTICATED,
ALREADY_EXISTS), or unreadable TLS or token files; 130 interrupted by SIGINT or SIGTERM (with
--delete the room is deleted first). (Abseil's flag parser exits 1 after --help.)
)";

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "smoke-scenario: %s\n", message.c_str());
  return code;
}

// --help lists the flags of this file and the connection flags.
bool IsOurFlagFile(absl::string_view filename) {
  return absl::EndsWith(filename, "smoke_scenario_main.cc") ||
         absl::EndsWith(filename, "connection_flags.cc");
}

bool IsUsageFlag(absl::string_view name) {
  for (absl::string_view usage : {"help", "helpfull", "helpshort", "helppackage", "version",
                                  "only_check_args", "helpon", "helpmatch"}) {
    if (name == usage) return true;
  }
  return false;
}

// Abseil's parser exits 1 on an unknown flag or a bad value; this tool promises 2 for every
// usage error, so the flags are checked first with the same parsers.
absl::Status CheckFlags(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    absl::string_view arg = argv[i];
    if (arg == "--") break;
    if (arg.size() < 2 || arg[0] != '-') continue;
    arg.remove_prefix(arg[1] == '-' ? 2 : 1);
    const size_t eq = arg.find('=');
    const absl::string_view name = arg.substr(0, eq);
    if (IsUsageFlag(name)) continue;
    absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
    if (flag == nullptr && absl::StartsWith(name, "no")) {
      flag = absl::FindCommandLineFlag(name.substr(2));
      if (flag != nullptr && flag->IsOfType<bool>() && eq == absl::string_view::npos) continue;
      flag = nullptr;
    }
    if (flag == nullptr) return absl::InvalidArgumentError(absl::StrCat("unknown flag --", name));
    std::string value;
    if (eq != absl::string_view::npos) {
      value = std::string(arg.substr(eq + 1));
    } else if (flag->IsOfType<bool>()) {
      continue;
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      return absl::InvalidArgumentError(absl::StrCat("flag --", name, " needs a value"));
    }
    std::string error;
    if (!flag->ParseFrom(value, &error)) {
      return absl::InvalidArgumentError(absl::StrCat("--", name, ": ", error));
    }
  }
  return absl::OkStatus();
}

// Writes the preview pair of a valid scenario and prints a line per image; false (the reason on
// stderr) when the directory or an image cannot be written.
bool WritePreview(const std::string& file, const smoke::v1::Scenario& scenario,
                  const std::string& dir) {
  absl::StatusOr<std::vector<smoke::client::PreviewFile>> written =
      smoke::client::WriteScenarioPreview(file, scenario, dir);
  if (!written.ok()) {
    Fail(kExitPreview, absl::StrCat("preview: ", written.status().message()));
    return false;
  }
  for (const smoke::client::PreviewFile& image : *written) {
    std::printf("%s\n", smoke::client::PreviewLine(image).c_str());
  }
  return true;
}

int Check(const std::vector<std::string>& files) {
  if (files.empty()) return Fail(kExitUsage, "check: no FILE given (see --help)");
  const std::string preview_dir = absl::GetFlag(FLAGS_preview);
  int code = kExitOk;
  for (const std::string& file : files) {
    smoke::client::ScenarioCheck check = smoke::client::CheckScenarioFile(file);
    if (check.ok()) {
      std::printf("%s\n", check.summary.c_str());
      for (const std::string& line : check.warning_lines) std::printf("%s\n", line.c_str());
      if (!preview_dir.empty() && !WritePreview(file, *check.scenario, preview_dir)) {
        code = kExitPreview;
      }
      continue;
    }
    for (const std::string& line : check.error_lines) std::printf("%s\n", line.c_str());
    code = kExitInvalidScenario;
  }
  return code;
}

int Run(const std::vector<std::string>& files) {
  if (files.size() != 1) {
    return Fail(kExitUsage, absl::StrCat("run: needs exactly one FILE, got ", files.size(),
                                         " (see --help)"));
  }
  const double time_scale = absl::GetFlag(FLAGS_time_scale);
  const double duration_s = absl::GetFlag(FLAGS_duration_s);
  const double progress_every_s = absl::GetFlag(FLAGS_progress_every_s);
  if (!std::isfinite(time_scale) || time_scale < 0.0) {
    return Fail(kExitUsage, absl::StrCat("--time_scale: must be > 0 (or 0 for the server's "
                                         "default), got ", time_scale));
  }
  if (!std::isfinite(duration_s) || duration_s < 0.0) {
    return Fail(kExitUsage, absl::StrCat("--duration_s: must be > 0 (or 0 for the default), got ",
                                         duration_s));
  }
  if (!std::isfinite(progress_every_s) || progress_every_s <= 0.0) {
    return Fail(kExitUsage,
                absl::StrCat("--progress_every_s: must be > 0, got ", progress_every_s));
  }

  smoke::client::ScenarioCheck check = smoke::client::CheckScenarioFile(files[0]);
  if (!check.ok()) {
    for (const std::string& line : check.error_lines) std::fprintf(stderr, "%s\n", line.c_str());
    return kExitInvalidScenario;
  }

  smoke::client::PlaybackOptions options;
  options.room_id = absl::GetFlag(FLAGS_room);
  if (options.room_id.empty()) options.room_id = smoke::client::DefaultRoomId(*check.scenario);
  options.mode = absl::GetFlag(FLAGS_server_side) ? smoke::client::PlaybackMode::kServer
                                                  : smoke::client::PlaybackMode::kClient;
  if (time_scale > 0.0) options.time_scale = time_scale;
  options.duration_s =
      duration_s > 0.0 ? duration_s : smoke::client::DefaultDurationS(*check.scenario);
  options.progress_every_s = progress_every_s;
  options.delete_room = absl::GetFlag(FLAGS_delete);
  options.stop = &g_stop;
  if (absl::Status valid = smoke::client::ValidatePlaybackOptions(options); !valid.ok()) {
    return Fail(kExitUsage, absl::StrCat("--", valid.message(), " (see --help)"));
  }

  absl::StatusOr<smoke::client::Connection> connection = smoke::client::ConnectionFromFlags();
  if (!connection.ok()) {
    const int code = connection.status().code() == absl::StatusCode::kInvalidArgument
                         ? kExitUsage
                         : kExitServer;
    return Fail(code, std::string(connection.status().message()));
  }
  const int event_count = check.scenario->events_size();
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
  smoke::client::ScenarioPlayer player(*connection, *std::move(check.scenario), options, stdout);
  absl::StatusOr<smoke::client::PlaybackReport> report = player.Run();
  if (!report.ok()) {
    if (report.status().code() == absl::StatusCode::kCancelled && g_stop.load()) {
      return Fail(kExitInterrupted, std::string(report.status().message()));
    }
    return Fail(kExitServer, absl::StrCat(absl::StatusCodeToString(report.status().code()), ": ",
                                          report.status().message()));
  }
  std::printf("done: %zu of %d events played, sim time %.2f s\n", report->events.size(),
              event_count, report->last_status.sim_time_s());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  absl::FlagsUsageConfig usage_config;
  usage_config.contains_helpshort_flags = IsOurFlagFile;
  usage_config.contains_help_flags = IsOurFlagFile;
  absl::SetFlagsUsageConfig(usage_config);
  absl::SetProgramUsageMessage(kUsage);
  if (absl::Status flags = CheckFlags(argc, argv); !flags.ok()) {
    return Fail(kExitUsage, absl::StrCat(flags.message(), " (see --help)"));
  }
  const std::vector<char*> rest = absl::ParseCommandLine(argc, argv);
  if (rest.size() < 2) return Fail(kExitUsage, "no command: check or run (see --help)");
  const std::string command = rest[1];
  const std::vector<std::string> files(rest.begin() + 2, rest.end());
  if (command == "check") return Check(files);
  if (command == "run") return Run(files);
  return Fail(kExitUsage,
              absl::StrCat("unknown command \"", command, "\": check or run (see --help)"));
}
