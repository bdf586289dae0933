// smoke-client: watches, records, replays and renders a room's frame stream from a smoke-server.
// The work is in the *_command.h files and render_frames.h on top of the client library
// (client/room_replica.h, client/frame_subscription.h, client/frame_recording.h); this file
// parses the command line and maps errors to exit codes.
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/reflection.h"
#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "client/tools/connection_flags.h"
#include "client/tools/record_command.h"
#include "client/tools/render_frames.h"
#include "client/tools/replay_command.h"
#include "client/tools/subscribe_flags.h"
#include "client/tools/control_command.h"
#include "client/tools/watch_command.h"

ABSL_FLAG(double, duration_s, 0.0, "Wall seconds to run; 0: until Ctrl-C (or --frames)");
ABSL_FLAG(double, refresh_s, 1.0, "watch: seconds between refreshes");
ABSL_FLAG(std::string, out, "", "record: the recording file to write");
ABSL_FLAG(int64_t, frames, -1, "Frames to record / PNGs to write; -1: the subcommand's default");
ABSL_FLAG(std::string, out_dir, "", "render: directory for the PNGs (created if missing)");
ABSL_FLAG(std::string, render_dir, "", "replay: render frames to PNGs in this directory");
ABSL_FLAG(int64_t, every, 1, "render / replay: render every Nth frame");
ABSL_FLAG(double, table_every_s, 1.0, "replay: simulated seconds between table rows");
ABSL_FLAG(int32_t, width, 640, "Image width, pixels");
ABSL_FLAG(int32_t, height, 360, "Image height, pixels");
ABSL_FLAG(bool, particles, true, "Draw the particles (--noparticles: the volume alone)");
ABSL_FLAG(bool, volume, true, "Ray-march the density grid (--novolume: particles alone)");
ABSL_FLAG(double, full_density, 8.0, "Particles per cell drawn nearly opaque (the model's rho0)");
ABSL_FLAG(std::string, camera_eye, "",
          "render / replay: camera position \"x,y,z\" in metres; default: above the building's "
          "(0, 0) corner, framing it");
ABSL_FLAG(std::string, camera_target, "",
          "render / replay: the point at the image centre \"x,y,z\" in metres; default: the "
          "room's centre");
// A string rather than std::optional<double>: Abseil reads optional flags under a sequence lock
// whose atomic_thread_fence ThreadSanitizer builds refuse (-Werror=tsan).
ABSL_FLAG(std::string, fov_deg, "",
          "render / replay: vertical field of view in degrees, (0, 180); default 60");

namespace {

constexpr int kExitOk = 0;
constexpr int kExitError = 1;
constexpr int kExitUsage = 2;

std::atomic<bool> g_interrupted{false};

extern "C" void OnInterrupt(int) {
  g_interrupted.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

constexpr char kConnectionHelp[] = R"(
Connection flags:
  --server HOST:PORT     smoke-server address (default 127.0.0.1:50051)
  --insecure             plaintext, for a loopback server started with --insecure; else TLS
  --tls_ca_file PEM      roots that sign the server certificate (default: the system's)
  --tls_cert_file PEM, --tls_key_file PEM   client certificate for mutual TLS
  --tls_server_name NAME name to check in the server certificate
  --token_file FILE      bearer token (first non-comment line); default: $SMOKE_TOKEN
)";

constexpr char kStreamHelp[] = R"(
Stream flags (smoke.v1.SubscribeRequest; docs/server.md):
  --channels LIST        comma list of grid, particles, metrics
  --rate_hz X            frames per simulated second, [0.01, 100] (default 10)
  --lod N                grid level of detail: 0 full, 1 2x, 2 4x downsampled
  --roi X0,Y0,Z0,X1,Y1,Z1  grid region of interest, metres
  --particle_budget N    most particles per batch (default: the server's 10,000)
  --position_bits N      position bits per axis, [4, 20]
  --max_position_error_m E  position error bound per axis, metres (overrides --position_bits)
  --heat_bits N          heat bits, [1, 8]
  --reconnect_initial_ms MS, --reconnect_max_ms MS   backoff between reconnects (250, 10000)
  --reconnect_max_attempts N   failed attempts in a row before giving up (0: never)
)";

constexpr char kRenderHelp[] = R"(
Image flags:
  --width W, --height H  image size in pixels (640 x 360)
  --noparticles, --novolume   leave the particles or the density volume out
  --full_density X       particles per cell drawn nearly opaque (8, the model's rho0)
  --camera_eye X,Y,Z     camera position, metres in the room frame (y up; default: above the
                         building's x = 0, z = 0 corner, far enough back to frame all of it)
  --camera_target X,Y,Z  the point at the image centre (default: the middle of the room)
  --fov_deg F            vertical field of view, degrees in (0, 180) (default 60)
)";

constexpr char kMainHelp[] = R"(smoke-client: watches, records, replays and renders a smoke-server room's frames, and
controls its rooms.

Usage:
  smoke-client watch ROOM [--duration_s T] [--refresh_s S] [stream and connection flags]
  smoke-client record ROOM --out FILE [--duration_s T] [--frames N] [flags]
  smoke-client replay FILE [--table_every_s S] [--render_dir DIR [--every N] [--frames N]]
  smoke-client render ROOM --out_dir DIR [--frames N] [--every N] [flags]
  smoke-client rooms | status ROOM | pause ROOM | resume ROOM | reset ROOM | delete ROOM
  smoke-client timescale ROOM FACTOR | ignite ROOM FIRE | extinguish ROOM FIRE
  smoke-client hrr ROOM FIRE KW | open ROOM OPENING | close ROOM OPENING   [connection flags]
  smoke-client help COMMAND      (or COMMAND --help)

Example, against a local development server (smoke-server --insecure):
  smoke-client watch kitchen --insecure --duration_s 30
  smoke-client record kitchen --insecure --out kitchen.smkrec --duration_s 60
  smoke-client replay kitchen.smkrec --render_dir out/kitchen --every 10
  smoke-client open kitchen door --insecure

Exit status: 0 success; 1 a server, connection, file or rendering error (the message gives
the status code, e.g. NOT_FOUND, UNAVAILABLE, INVALID_ARGUMENT from the server, DATA_LOSS
for a corrupt recording); 2 a usage error (no or unknown command, a missing argument, an
unknown flag, a flag of another command or a bad value).
The client library and the recording format are described in docs/client.md.
)";

constexpr char kWatchHelp[] = R"(smoke-client watch ROOM: a live view of a room's stream.

Usage:
  smoke-client watch ROOM [--duration_s T] [--refresh_s S] [stream and connection flags]

About once per --refresh_s second it shows the connection state, frames/s and kbit/s of the
stream, the frame counters (received, decoded, undecodable, awaiting a keyframe, dropped by
the server), reconnects, the simulated time and tick, the layer height, the particle counts,
each fire's HRR and each probe's visibility, soot and further readings. On a terminal the
table is redrawn in place; otherwise one line of key=value pairs is printed per refresh.
--duration_s T stops after T wall seconds (0: until Ctrl-C). Default channels: metrics.
A dropped stream is reconnected with exponential backoff; NOT_FOUND, PERMISSION_DENIED,
UNAUTHENTICATED and INVALID_ARGUMENT end the command.
)";

constexpr char kRecordHelp[] = R"(smoke-client record ROOM --out FILE: writes a room's frames to a recording.

Usage:
  smoke-client record ROOM --out FILE [--duration_s T] [--frames N] [stream and connection flags]

Writes the frames as the server sent them, each with its receive time and the server's tick
time, after a header holding the room's description (GetRoom): the recording format of
docs/client.md. Stops after --duration_s wall seconds, --frames frames (default: no limit) or
Ctrl-C, whichever comes first; the file is complete in every case. Default channels:
grid, particles, metrics. Reconnects like watch; a gap in the receive times shows a drop.
)";

constexpr char kReplayHelp[] = R"(smoke-client replay FILE: decodes a recording and prints what it held.

Usage:
  smoke-client replay FILE [--table_every_s S] [--render_dir DIR [--every N] [--frames N]
                       [image flags]]

Prints the room, then a table of simulated time, tick, layer height, particles alive and each
probe's visibility every --table_every_s simulated seconds, then the totals: frames (decoded,
keyframes, undecodable), simulated and received duration, frame bytes and kbit/s. A corrupt
or truncated file stops with DATA_LOSS naming the frame index and byte offset. With
--render_dir every --every-th decoded frame (at most --frames, default all) is rendered to
DIR/frame_<tick>.png: the building of the recording's header (walls, obstacles, openings as
they stood when the recording began) and the smoke, from the camera flags (default: from above
a corner, framing the whole building; docs/render.md).
)";

constexpr char kRenderCommandHelp[] = R"(smoke-client render ROOM --out_dir DIR: renders a live room to PNGs.

Usage:
  smoke-client render ROOM --out_dir DIR [--frames N] [--every N] [--duration_s T]
                       [image, stream and connection flags]

Writes DIR/frame_<tick>.png for the newest frame whenever at least --every frames arrived since
the last image, until --frames images (default 10), --duration_s wall seconds or Ctrl-C.
Default channels: grid, particles, metrics. The room's size and building (walls, obstacles,
openings) come from GetRoom at the start, the openings' states from GetRoomStatus before each
image; the view from the camera flags (default: from above a corner, framing the building).
)";

constexpr char kControlHelp[] = R"(smoke-client room controls: one request to the server each.

Usage:
  smoke-client rooms                       every room, a line each
  smoke-client status ROOM                 the room's time, layer, particles, fires, openings
  smoke-client pause ROOM | resume ROOM | reset ROOM | delete ROOM
  smoke-client timescale ROOM FACTOR       simulated seconds per wall second
  smoke-client ignite ROOM FIRE | extinguish ROOM FIRE
  smoke-client hrr ROOM FIRE KW            a physical fire's heat-release rate from now on
  smoke-client open ROOM OPENING | close ROOM OPENING
                                           [connection flags]

Each prints the room's status line as the server answered ("ROOM: t 12.5 s, paused no, x1,
layer 1.84 m, 5123 particles; fires: pan burning 100 kW; openings: door open"); delete prints
"deleted ROOM". The server's error comes back with its code (NOT_FOUND: no such room, fire or
opening; PERMISSION_DENIED: an observer's token changes nothing; FAILED_PRECONDITION: hrr on a
bare model source), exit status 1.
)";

struct Command {
  std::string name;
  const char* help;
  std::vector<std::string> flags;  // besides the connection and stream flags when `live`
  bool live;
  bool control = false;  // a room control: connection flags only (control_command.h)
};

const std::vector<Command>& Commands() {
  static std::vector<Command>* const commands = new std::vector<Command>{
      {"watch", kWatchHelp, {"duration_s", "refresh_s"}, true},
      {"record", kRecordHelp, {"out", "duration_s", "frames"}, true},
      {"replay", kReplayHelp,
       {"table_every_s", "render_dir", "every", "frames", "width", "height", "particles",
        "volume", "full_density", "camera_eye", "camera_target", "fov_deg"},
       false},
      {"render", kRenderCommandHelp,
       {"out_dir", "frames", "every", "duration_s", "width", "height", "particles", "volume",
        "full_density", "camera_eye", "camera_target", "fov_deg"},
       true},
  };
  static const bool with_controls = [] {
    for (const std::string& line : smoke::client::ControlActions()) {
      commands->push_back({line.substr(0, line.find(' ')), kControlHelp, {}, false, true});
    }
    return true;
  }();
  (void)with_controls;
  return *commands;
}

const std::vector<std::string>& ConnectionFlagNames() {
  static const std::vector<std::string>* const names = new std::vector<std::string>{
      "server", "insecure", "tls_ca_file", "tls_cert_file", "tls_key_file", "tls_server_name",
      "token_file"};
  return *names;
}

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "smoke-client: %s\n", message.c_str());
  return code;
}

// Before the command ran, InvalidArgument is a usage error; once it runs, every error is one of
// the run (a file that is not a recording, the server refusing the stream settings).
int FailStatus(const std::string& command, const absl::Status& status, bool ran) {
  return Fail(!ran && status.code() == absl::StatusCode::kInvalidArgument ? kExitUsage : kExitError,
              absl::StrCat(command, ": ", absl::StatusCodeToString(status.code()), ": ",
                           status.message()));
}

void PrintHelp(const Command& command) {
  std::fputs(command.help, stdout);
  const bool renders = command.name == "render" || command.name == "replay";
  if (renders) std::fputs(kRenderHelp, stdout);
  if (command.live) std::fputs(kStreamHelp, stdout);
  if (command.live || command.control) std::fputs(kConnectionHelp, stdout);
}

bool IsHelp(absl::string_view arg) {
  return arg == "--help" || arg == "-help" || arg == "-h" || arg == "--helpfull" ||
         arg == "--helpshort";
}

// Abseil's parser exits 1 on an unknown flag or a bad value and knows no subcommands; this tool
// promises 2 for every usage error and rejects a flag of another subcommand, so the flags are
// checked first with the same parsers.
absl::Status CheckFlags(const Command& command, const std::vector<char*>& args) {
  std::set<std::string> allowed(command.flags.begin(), command.flags.end());
  if (command.live || command.control) {
    allowed.insert(ConnectionFlagNames().begin(), ConnectionFlagNames().end());
  }
  if (command.live) {
    allowed.insert(smoke::client::SubscribeFlagNames().begin(),
                   smoke::client::SubscribeFlagNames().end());
  }
  for (size_t i = 1; i < args.size(); ++i) {
    absl::string_view arg = args[i];
    if (arg == "--") break;
    if (arg.size() < 2 || arg[0] != '-') continue;
    arg.remove_prefix(arg[1] == '-' ? 2 : 1);
    const size_t eq = arg.find('=');
    std::string name(arg.substr(0, eq));
    bool negated = false;
    if (allowed.count(name) == 0 && absl::StartsWith(name, "no") &&
        allowed.count(name.substr(2)) != 0) {
      name = name.substr(2);
      negated = true;
    }
    if (allowed.count(name) == 0) {
      const bool elsewhere = absl::FindCommandLineFlag(name) != nullptr;
      return absl::InvalidArgumentError(
          absl::StrCat(elsewhere ? "--" : "unknown flag --", name,
                       elsewhere ? " is not a flag of " : " for ", command.name,
                       " (see smoke-client ", command.name, " --help)"));
    }
    absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
    if (flag == nullptr) return absl::InternalError(absl::StrCat("flag --", name, " not linked"));
    if (negated) {
      if (!flag->IsOfType<bool>() || eq != absl::string_view::npos) {
        return absl::InvalidArgumentError(absl::StrCat("unknown flag --no", name));
      }
      continue;
    }
    std::string value;
    if (eq != absl::string_view::npos) {
      value = std::string(arg.substr(eq + 1));
    } else if (flag->IsOfType<bool>()) {
      continue;
    } else if (i + 1 < args.size()) {
      value = args[++i];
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

absl::StatusOr<absl::Duration> DurationFlag() {
  const double duration_s = absl::GetFlag(FLAGS_duration_s);
  if (!(duration_s >= 0.0) || duration_s > 1e9) {
    return absl::InvalidArgumentError(
        absl::StrCat("--duration_s: must be >= 0 (0: until Ctrl-C), got ", duration_s));
  }
  return absl::Seconds(duration_s);
}

absl::StatusOr<smoke::render::RenderSettings> RenderSettingsFromFlags() {
  smoke::render::RenderSettings settings;
  settings.width = absl::GetFlag(FLAGS_width);
  settings.height = absl::GetFlag(FLAGS_height);
  settings.particles = absl::GetFlag(FLAGS_particles);
  settings.volume = absl::GetFlag(FLAGS_volume);
  settings.full_density = static_cast<float>(absl::GetFlag(FLAGS_full_density));
  for (const auto& [name, value] : {std::pair{"width", settings.width},
                                    std::pair{"height", settings.height}}) {
    if (value < 1 || value > smoke::render::kMaxImageSize) {
      return absl::InvalidArgumentError(absl::StrCat("--", name, ": must be in [1, ",
                                                     smoke::render::kMaxImageSize, "], got ",
                                                     value));
    }
  }
  if (!(settings.full_density > 0.0f) || !std::isfinite(settings.full_density)) {
    return absl::InvalidArgumentError(absl::StrCat("--full_density: must be finite and > 0, got ",
                                                   absl::GetFlag(FLAGS_full_density)));
  }
  return settings;
}

absl::StatusOr<smoke::render::CameraChoice> CameraFromFlags() {
  const std::string fov_text = absl::GetFlag(FLAGS_fov_deg);
  std::optional<double> fov_deg;
  if (!fov_text.empty()) {
    double value = 0.0;
    if (!absl::SimpleAtod(fov_text, &value)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--fov_deg: not a number: \"", fov_text, "\""));
    }
    fov_deg = value;
  }
  return smoke::render::ParseCameraChoice(absl::GetFlag(FLAGS_camera_eye),
                                          absl::GetFlag(FLAGS_camera_target), fov_deg);
}

absl::StatusOr<uint64_t> EveryFlag() {
  const int64_t every = absl::GetFlag(FLAGS_every);
  if (every < 1) return absl::InvalidArgumentError(absl::StrCat("--every: must be >= 1, got ", every));
  return static_cast<uint64_t>(every);
}

// --frames: -1 gives `fallback`; otherwise >= `minimum`.
absl::StatusOr<uint64_t> FramesFlag(uint64_t fallback, int64_t minimum) {
  const int64_t frames = absl::GetFlag(FLAGS_frames);
  if (frames == -1) return fallback;
  if (frames < minimum) {
    return absl::InvalidArgumentError(
        absl::StrCat("--frames: must be >= ", minimum, ", got ", frames));
  }
  return static_cast<uint64_t>(frames);
}

// The live commands' common part: exactly one ROOM, the request and the connection.
struct LiveSetup {
  smoke::v1::SubscribeRequest request;
  smoke::client::ReconnectPolicy reconnect;
};

absl::StatusOr<LiveSetup> LiveFromFlags(const std::vector<std::string>& positional,
                                        const std::vector<smoke::v1::Channel>& channels) {
  if (positional.size() != 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("needs exactly one ROOM, got ", positional.size(),
                     positional.empty() ? "" : absl::StrCat(" (", absl::StrJoin(positional, " "), ")")));
  }
  LiveSetup setup;
  absl::StatusOr<smoke::v1::SubscribeRequest> request =
      smoke::client::SubscribeRequestFromFlags(positional[0], channels);
  if (!request.ok()) return request.status();
  setup.request = *std::move(request);
  absl::StatusOr<smoke::client::ReconnectPolicy> reconnect =
      smoke::client::ReconnectPolicyFromFlags();
  if (!reconnect.ok()) return reconnect.status();
  setup.reconnect = *reconnect;
  return setup;
}

absl::Status RunCommand(const Command& command, const std::vector<std::string>& positional,
                        bool* ran) {
  const std::vector<smoke::v1::Channel> all = {smoke::v1::CHANNEL_GRID,
                                               smoke::v1::CHANNEL_PARTICLES,
                                               smoke::v1::CHANNEL_METRICS};
  if (command.control) {
    smoke::client::ControlRequest request;
    if (absl::Status st = smoke::client::ParseControl(command.name, positional, &request);
        !st.ok()) {
      return st;
    }
    absl::StatusOr<smoke::client::Connection> connection = smoke::client::ConnectionFromFlags();
    if (!connection.ok()) return connection.status();
    *ran = true;
    return smoke::client::RunControl(*connection, request, stdout);
  }
  if (command.name == "replay") {
    if (positional.size() != 1) {
      return absl::InvalidArgumentError(
          absl::StrCat("needs exactly one FILE, got ", positional.size()));
    }
    smoke::client::ReplayOptions options;
    options.path = positional[0];
    options.table_every_s = absl::GetFlag(FLAGS_table_every_s);
    if (!(options.table_every_s > 0.0) || !std::isfinite(options.table_every_s)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--table_every_s: must be finite and > 0, got ", options.table_every_s));
    }
    options.render_dir = absl::GetFlag(FLAGS_render_dir);
    absl::StatusOr<smoke::render::RenderSettings> settings = RenderSettingsFromFlags();
    if (!settings.ok()) return settings.status();
    options.render_settings = *settings;
    absl::StatusOr<smoke::render::CameraChoice> camera = CameraFromFlags();
    if (!camera.ok()) return camera.status();
    options.camera = *camera;
    absl::StatusOr<uint64_t> every = EveryFlag();
    if (!every.ok()) return every.status();
    options.render_every = *every;
    absl::StatusOr<uint64_t> frames = FramesFlag(0, 1);
    if (!frames.ok()) return frames.status();
    options.render_frames = *frames;
    *ran = true;
    return smoke::client::RunReplay(options, stdout);
  }

  absl::StatusOr<absl::Duration> duration = DurationFlag();
  if (!duration.ok()) return duration.status();
  absl::StatusOr<LiveSetup> setup = LiveFromFlags(
      positional, command.name == "watch" ? std::vector<smoke::v1::Channel>{smoke::v1::CHANNEL_METRICS}
                                          : all);
  if (!setup.ok()) return setup.status();
  // Validate every flag before connecting, so usage errors never wait on the network.
  smoke::client::WatchOptions watch;
  smoke::client::RecordOptions record;
  smoke::client::LiveRenderOptions render;
  if (command.name == "watch") {
    const double refresh_s = absl::GetFlag(FLAGS_refresh_s);
    if (!(refresh_s >= 0.05 && refresh_s <= 3600.0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--refresh_s: must be in [0.05, 3600], got ", refresh_s));
    }
    watch.request = setup->request;
    watch.reconnect = setup->reconnect;
    watch.duration = *duration;
    watch.refresh = absl::Seconds(refresh_s);
    watch.terminal = ::isatty(::fileno(stdout)) == 1;
  } else if (command.name == "record") {
    record.request = setup->request;
    record.reconnect = setup->reconnect;
    record.out_path = absl::GetFlag(FLAGS_out);
    if (record.out_path.empty()) return absl::InvalidArgumentError("--out: required (a FILE)");
    record.duration = *duration;
    absl::StatusOr<uint64_t> frames = FramesFlag(0, 0);
    if (!frames.ok()) return frames.status();
    record.frames = *frames;
  } else {
    render.request = setup->request;
    render.reconnect = setup->reconnect;
    render.out_dir = absl::GetFlag(FLAGS_out_dir);
    if (render.out_dir.empty()) return absl::InvalidArgumentError("--out_dir: required (a DIR)");
    render.duration = *duration;
    absl::StatusOr<uint64_t> frames = FramesFlag(10, 1);
    if (!frames.ok()) return frames.status();
    render.frames = *frames;
    absl::StatusOr<uint64_t> every = EveryFlag();
    if (!every.ok()) return every.status();
    render.every = *every;
    absl::StatusOr<smoke::render::RenderSettings> settings = RenderSettingsFromFlags();
    if (!settings.ok()) return settings.status();
    render.settings = *settings;
    absl::StatusOr<smoke::render::CameraChoice> camera = CameraFromFlags();
    if (!camera.ok()) return camera.status();
    render.camera = *camera;
  }

  absl::StatusOr<smoke::client::Connection> connection = smoke::client::ConnectionFromFlags();
  if (!connection.ok()) return connection.status();
  std::signal(SIGINT, OnInterrupt);
  *ran = true;
  if (command.name == "watch") return smoke::client::RunWatch(*connection, watch, g_interrupted, stdout);
  if (command.name == "record") {
    return smoke::client::RunRecord(*connection, record, g_interrupted, stdout);
  }
  return smoke::client::RunRender(*connection, render, g_interrupted, stdout);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kMainHelp, stderr);
    return kExitUsage;
  }
  const std::string name = argv[1];
  if (IsHelp(name)) {
    std::fputs(kMainHelp, stdout);
    return kExitOk;
  }
  const bool help_command = name == "help";
  const std::string wanted = help_command ? (argc > 2 ? argv[2] : "") : name;
  const Command* command = nullptr;
  for (const Command& candidate : Commands()) {
    if (candidate.name == wanted) command = &candidate;
  }
  if (help_command && wanted.empty()) {
    std::fputs(kMainHelp, stdout);
    return kExitOk;
  }
  if (command == nullptr) {
    return Fail(kExitUsage, absl::StrCat("unknown command \"", wanted,
                                         "\" (want watch, record, replay, render or a room control such as rooms, "
                                         "status, pause, ignite or open; see --help)"));
  }
  if (help_command) {
    PrintHelp(*command);
    return kExitOk;
  }
  // The command's own arguments, as if it were the program.
  std::vector<char*> args = {argv[0]};
  for (int i = 2; i < argc; ++i) {
    if (IsHelp(argv[i])) {
      PrintHelp(*command);
      return kExitOk;
    }
    args.push_back(argv[i]);
  }
  if (absl::Status status = CheckFlags(*command, args); !status.ok()) {
    return Fail(kExitUsage, absl::StrCat(command->name, ": ", status.message()));
  }
  const std::vector<char*> rest = absl::ParseCommandLine(static_cast<int>(args.size()), args.data());
  const std::vector<std::string> positional(rest.begin() + 1, rest.end());
  bool ran = false;
  if (absl::Status status = RunCommand(*command, positional, &ran); !status.ok()) {
    return FailStatus(command->name, status, ran);
  }
  return kExitOk;
}
