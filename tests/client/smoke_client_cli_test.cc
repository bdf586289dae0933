// The smoke-client binary: --help of every subcommand, usage errors and their exit codes, and
// record -> replay and watch end to end against a real in-process server.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "client/frame_recording.h"
#include "gtest/gtest.h"
#include "tests/server/test_server.h"

namespace smoke::client {
namespace {

struct Result {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

Result RunBinary(const std::string& binary, const std::string& args) {
  const std::string command = absl::StrCat(binary, " ", args, " 2>&1 </dev/null");
  Result result;
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) result.output.append(buffer, n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

Result RunClient(const std::string& args) { return RunBinary(SMOKE_CLIENT_BINARY, args); }

TEST(ClientCliTest, HelpForEverySubcommandExitsZero) {
  struct Case {
    std::string args;
    std::vector<std::string> mentions;
  };
  const std::vector<Case> cases = {
      {"--help", {"smoke-client watch ROOM", "record ROOM --out FILE", "replay FILE", "Exit status"}},
      {"help", {"smoke-client render ROOM"}},
      {"watch --help", {"smoke-client watch ROOM", "--duration_s", "--channels", "--server"}},
      {"help record", {"--out FILE", "--frames", "--rate_hz", "--token_file"}},
      {"replay --help", {"--render_dir", "--table_every_s", "--width", "DATA_LOSS"}},
      {"render --help", {"--out_dir", "--every", "--noparticles", "--particle_budget"}},
      {"record kitchen --out x --help", {"smoke-client record ROOM"}},
      {"open --help", {"smoke-client open ROOM OPENING", "FAILED_PRECONDITION", "--token_file"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const Result result = RunClient(c.args);
    EXPECT_EQ(result.exit_code, 0) << result.output;
    for (const std::string& mention : c.mentions) {
      EXPECT_TRUE(absl::StrContains(result.output, mention)) << mention << "\n" << result.output;
    }
  }
  // watch's help does not offer replay's flags.
  EXPECT_FALSE(absl::StrContains(RunClient("watch --help").output, "--render_dir"));
}

TEST(ClientCliTest, UsageErrorsExitTwoWithTheReason) {
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"", "Usage:"},
      {"frobnicate", "unknown command \"frobnicate\""},
      {"watch", "needs exactly one ROOM, got 0"},
      {"watch a b", "needs exactly one ROOM, got 2 (a b)"},
      {"watch r --out x", "--out is not a flag of watch"},
      {"watch r --bogus", "unknown flag --bogus for watch"},
      {"watch r --lod 9", "--lod: must be 0, 1 or 2, got 9"},
      {"watch r --rate_hz fast", "--rate_hz"},
      {"watch r --rate_hz 0", "--rate_hz: must be in [0.01, 100]"},
      {"watch r --channels grid,smell", "unknown channel \"smell\""},
      {"watch r --channels grid,grid", "\"grid\" repeated"},
      {"watch r --roi 0,0,0,1,1", "--roi: want 6 numbers"},
      {"watch r --roi 0,0,0,1,-1,1", "min must be below max on axis y"},
      {"watch r --duration_s -1", "--duration_s: must be >= 0"},
      {"watch r --reconnect_initial_ms 0", "--reconnect_initial_ms: must be finite and > 0"},
      {"record r", "--out: required"},
      {"record r --out f --frames -5", "--frames: must be >= 0"},
      {"render r", "--out_dir: required"},
      {"render r --out_dir d --width 0", "--width: must be in [1, 8192]"},
      {"replay", "needs exactly one FILE, got 0"},
      {"replay f --table_every_s 0", "--table_every_s: must be finite and > 0"},
      {"replay f --server x", "--server is not a flag of replay"},
      {"replay f --every 0", "--every: must be >= 1"},
      {"watch r --server=", "address: empty"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const Result result = RunClient(c.args);
    EXPECT_EQ(result.exit_code, 2) << result.output;
    EXPECT_TRUE(absl::StrContains(result.output, c.message)) << result.output;
  }
}

TEST(ClientCliTest, BadCameraFlagsExitTwoNamingTheFlag) {
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"render r --out_dir d --camera_eye 1,2", "--camera_eye: want x,y,z"},
      {"render r --out_dir d --camera_target 1,up,3", "--camera_target: y \"up\" is not a number"},
      {"render r --out_dir d --camera_eye=1,inf,3", "--camera_eye: y \"inf\" is not finite"},
      {"render r --out_dir d --fov_deg 180", "--fov_deg: must be finite and in (0, 180) degrees"},
      {"render r --out_dir d --fov_deg wide", "--fov_deg"},
      {"replay f --fov_deg 0", "--fov_deg: must be finite and in (0, 180) degrees, got 0"},
      {"replay f --camera_eye 1,2,3 --camera_target 1,2,3",
       "--camera_eye and --camera_target: both are (1, 2, 3)"},
      {"watch r --camera_eye 1,2,3", "--camera_eye is not a flag of watch"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const Result result = RunClient(c.args);
    EXPECT_EQ(result.exit_code, 2) << result.output;
    EXPECT_TRUE(absl::StrContains(result.output, c.message)) << result.output;
  }
  EXPECT_TRUE(absl::StrContains(RunClient("render --help").output, "--camera_eye X,Y,Z"));
  EXPECT_TRUE(absl::StrContains(RunClient("replay --help").output, "--fov_deg F"));
}

TEST(ClientCliTest, RuntimeErrorsExitOne) {
  testing::TempDir dir;
  const std::string garbage = dir.Write("garbage.smkrec", "this is not a recording at all");
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {absl::StrCat("replay ", dir.path(), "/missing.smkrec"), "NOT_FOUND"},
      {absl::StrCat("replay ", garbage), "not a smoke recording"},
      {"watch r --insecure --token_file /nonexistent/token", "NOT_FOUND: /nonexistent/token"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const Result result = RunClient(c.args);
    EXPECT_EQ(result.exit_code, 1) << result.output;
    EXPECT_TRUE(absl::StrContains(result.output, c.message)) << result.output;
  }
}

TEST(ClientCliTest, RecordThenReplayEndToEnd) {
  testing::TestServer server(testing::TestServerOptions{.tokens = false, .queue_frames = 8,
                                                        .max_rooms = 8});
  auto stub = server.Stub();
  testing::CreateRoom(*stub, "kitchen", testing::SmallScenario(), 10.0);
  testing::TempDir dir;
  const std::string path = dir.path() + "/kitchen.smkrec";
  const Result record = RunClient(absl::StrCat("record kitchen --server ", server.address(),
                                               " --insecure --out ", path,
                                               " --frames 25 --particle_budget 500"));
  ASSERT_EQ(record.exit_code, 0) << record.output;
  EXPECT_TRUE(absl::StrContains(record.output, "recorded 25 frames")) << record.output;

  // The file as the library reads it: the room's header, 25 frames, a keyframe first.
  absl::StatusOr<std::unique_ptr<FrameRecordingReader>> reader = FrameRecordingReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->room_info().room_id(), "kitchen");
  EXPECT_DOUBLE_EQ((*reader)->room_info().size_m().x(), 2.0);
  RecordedFrame recorded;
  int frames = 0;
  int64_t last_receive = 0;
  while (true) {
    absl::StatusOr<bool> more = (*reader)->Next(&recorded);
    ASSERT_TRUE(more.ok()) << more.status();
    if (!*more) break;
    if (frames == 0) {
      EXPECT_TRUE(recorded.frame.keyframe());
    }
    EXPECT_TRUE(recorded.frame.has_grid());
    EXPECT_TRUE(recorded.frame.has_particles());
    EXPECT_GE(recorded.receive_time_unix_us, last_receive);
    last_receive = recorded.receive_time_unix_us;
    ++frames;
  }
  EXPECT_EQ(frames, 25);

  const Result replay = RunClient(absl::StrCat("replay ", path, " --table_every_s 0.5"));
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  EXPECT_TRUE(absl::StrContains(replay.output, "room kitchen (scenario small), 2.00 x 2.00 x 2.00 m"))
      << replay.output;
  EXPECT_TRUE(absl::StrContains(replay.output, "frames 25 (25 decoded")) << replay.output;
  EXPECT_TRUE(absl::StrContains(replay.output, "0 undecodable")) << replay.output;
  EXPECT_TRUE(absl::StrContains(replay.output, "layer_height_m")) << replay.output;
  EXPECT_TRUE(absl::StrContains(replay.output, "p1.visibility_m")) << replay.output;
  // 25 frames at 10 Hz of simulated time span 2.4 s: rows every 0.5 s give 5 rows.
  int rows = 0;
  for (absl::string_view line : absl::StrSplit(replay.output, '\n')) {
    std::vector<std::string> words = absl::StrSplit(line, ' ', absl::SkipEmpty());
    double t = 0.0;
    if (words.size() >= 5 && absl::SimpleAtod(words[0], &t)) ++rows;
  }
  EXPECT_EQ(rows, 5) << replay.output;

  // A truncated copy names the frame and the byte offset, exit 1.
  const std::string cut = dir.path() + "/cut.smkrec";
  std::filesystem::copy_file(path, cut);
  std::filesystem::resize_file(cut, std::filesystem::file_size(path) - 7);
  const Result broken = RunClient("replay " + cut);
  EXPECT_EQ(broken.exit_code, 1) << broken.output;
  EXPECT_TRUE(absl::StrContains(broken.output, "DATA_LOSS")) << broken.output;
  EXPECT_TRUE(absl::StrContains(broken.output, "frame 24 at byte")) << broken.output;
}

TEST(ClientCliTest, WatchPrintsLinesWhenNotATerminalAndStopsOnUnknownRooms) {
  testing::TestServer server(testing::TestServerOptions{.tokens = false, .queue_frames = 8,
                                                        .max_rooms = 8});
  auto stub = server.Stub();
  testing::CreateRoom(*stub, "kitchen", testing::SmallScenario(), 2.0);
  const Result watch = RunClient(absl::StrCat("watch kitchen --server ", server.address(),
                                              " --insecure --duration_s 2.6 --refresh_s 0.5"));
  ASSERT_EQ(watch.exit_code, 0) << watch.output;
  int lines = 0;
  for (absl::string_view line : absl::StrSplit(watch.output, '\n')) {
    if (!absl::StartsWith(line, "wall_s=")) continue;
    ++lines;
    EXPECT_FALSE(absl::StrContains(line, "\033")) << "no terminal codes in plain output";
  }
  EXPECT_GE(lines, 4) << watch.output;
  EXPECT_TRUE(absl::StrContains(watch.output, "state=streaming")) << watch.output;
  EXPECT_TRUE(absl::StrContains(watch.output, "layer_height_m=")) << watch.output;
  EXPECT_TRUE(absl::StrContains(watch.output, "p1.visibility_m=")) << watch.output;
  EXPECT_TRUE(absl::StrContains(watch.output, "reconnects=0")) << watch.output;

  const Result missing = RunClient(absl::StrCat("watch nope --server ", server.address(),
                                                " --insecure --duration_s 20"));
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_TRUE(absl::StrContains(missing.output, "NOT_FOUND")) << missing.output;
  EXPECT_TRUE(absl::StrContains(missing.output, "nope")) << missing.output;
}

TEST(ClientCliTest, RoomControlsChangeTheRoomAndReportItsStatus) {
  testing::TestServer server(testing::TestServerOptions{.tokens = false, .queue_frames = 8,
                                                        .max_rooms = 8});
  auto stub = server.Stub();
  testing::CreateRoom(*stub, "kitchen", testing::SmallScenario(), 2.0);
  const auto control = [&](const std::string& args) {
    return RunClient(absl::StrCat(args, " --server ", server.address(), " --insecure"));
  };
  const Result rooms = control("rooms");
  ASSERT_EQ(rooms.exit_code, 0) << rooms.output;
  EXPECT_TRUE(absl::StrContains(rooms.output, "kitchen: t ")) << rooms.output;
  EXPECT_TRUE(absl::StrContains(rooms.output, "(scenario small, cpu, ")) << rooms.output;

  const Result paused = control("pause kitchen");
  ASSERT_EQ(paused.exit_code, 0) << paused.output;
  EXPECT_TRUE(absl::StrContains(paused.output, "paused yes")) << paused.output;
  const Result ignited = control("ignite kitchen f2");
  ASSERT_EQ(ignited.exit_code, 0) << ignited.output;
  EXPECT_TRUE(absl::StrContains(ignited.output, "f2 burning")) << ignited.output;
  const Result shut = control("close kitchen door");
  ASSERT_EQ(shut.exit_code, 0) << shut.output;
  EXPECT_TRUE(absl::StrContains(shut.output, "door shut")) << shut.output;
  const Result opened = control("open kitchen door");
  EXPECT_TRUE(absl::StrContains(opened.output, "door open")) << opened.output;
  const Result out = control("extinguish kitchen f1");
  EXPECT_TRUE(absl::StrContains(out.output, "f1 out")) << out.output;
  const Result scaled = control("timescale kitchen 2");
  EXPECT_TRUE(absl::StrContains(scaled.output, ", x2, ")) << scaled.output;
  const Result resumed = control("resume kitchen");
  EXPECT_TRUE(absl::StrContains(resumed.output, "paused no")) << resumed.output;
  const Result status = control("status kitchen");
  EXPECT_EQ(status.exit_code, 0) << status.output;
  EXPECT_TRUE(absl::StrContains(status.output, "f2 burning")) << status.output;

  // The server's errors come back with their code, exit 1; bad arguments are usage, exit 2.
  const Result bare = control("hrr kitchen f1 100");
  EXPECT_EQ(bare.exit_code, 1) << bare.output;
  EXPECT_TRUE(absl::StrContains(bare.output, "FAILED_PRECONDITION")) << bare.output;
  const Result unknown = control("open kitchen hatch");
  EXPECT_EQ(unknown.exit_code, 1) << unknown.output;
  EXPECT_TRUE(absl::StrContains(unknown.output, "hatch")) << unknown.output;
  EXPECT_EQ(control("hrr kitchen f1 lots").exit_code, 2);
  EXPECT_EQ(control("open kitchen").exit_code, 2);

  const Result deleted = control("delete kitchen");
  EXPECT_EQ(deleted.exit_code, 0) << deleted.output;
  EXPECT_TRUE(absl::StrContains(deleted.output, "deleted kitchen")) << deleted.output;
  const Result gone = control("status kitchen");
  EXPECT_EQ(gone.exit_code, 1) << gone.output;
  EXPECT_TRUE(absl::StrContains(gone.output, "NOT_FOUND")) << gone.output;
  EXPECT_TRUE(absl::StrContains(control("rooms").output, "no rooms"));
}

TEST(ClientCliTest, RenderAndReplayRenderWritePngs) {
  testing::TestServer server(testing::TestServerOptions{.tokens = false, .queue_frames = 8,
                                                        .max_rooms = 8});
  auto stub = server.Stub();
  testing::CreateRoom(*stub, "kitchen", testing::SmallScenario(), 10.0);
  testing::TempDir dir;
  const std::string live_dir = dir.path() + "/live";
  const Result render = RunClient(absl::StrCat("render kitchen --server ", server.address(),
                                               " --insecure --out_dir ", live_dir,
                                               " --frames 2 --every 3 --width 96 --height 64",
                                               " --camera_eye=3,4,-2 --camera_target=1,0.5,1"));
  ASSERT_EQ(render.exit_code, 0) << render.output;
  int pngs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(live_dir)) {
    EXPECT_EQ(entry.path().extension(), ".png");
    EXPECT_GT(entry.file_size(), 100u);
    ++pngs;
  }
  EXPECT_EQ(pngs, 2) << render.output;

  const std::string path = dir.path() + "/k.smkrec";
  ASSERT_EQ(RunClient(absl::StrCat("record kitchen --server ", server.address(),
                                   " --insecure --out ", path, " --frames 6"))
                .exit_code,
            0);
  const std::string replay_dir = dir.path() + "/replay";
  const Result replay = RunClient(absl::StrCat("replay ", path, " --render_dir ", replay_dir,
                                               " --every 2 --width 96 --height 64 --fov_deg 40"));
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  EXPECT_TRUE(absl::StrContains(replay.output, "rendered 3 frames")) << replay.output;
  pngs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(replay_dir)) {
    EXPECT_TRUE(absl::StartsWith(entry.path().filename().string(), "frame_"));
    ++pngs;
  }
  EXPECT_EQ(pngs, 3);
}

TEST(ClientCliTest, ExampleProgramPrintsSnapshots) {
  testing::TestServer server(testing::TestServerOptions{.tokens = false, .queue_frames = 8,
                                                        .max_rooms = 8});
  auto stub = server.Stub();
  testing::CreateRoom(*stub, "kitchen", testing::SmallScenario(), 5.0);
  const Result example = RunBinary(SMOKE_CLIENT_EXAMPLE_BINARY, server.address() + " kitchen 1.5");
  ASSERT_EQ(example.exit_code, 0) << example.output;
  EXPECT_TRUE(absl::StrContains(example.output, "grid cells     512")) << example.output;
  EXPECT_TRUE(absl::StrContains(example.output, "state streaming")) << example.output;
  const Result missing = RunBinary(SMOKE_CLIENT_EXAMPLE_BINARY, server.address() + " nope 5");
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_TRUE(absl::StrContains(missing.output, "NOT_FOUND")) << missing.output;
  EXPECT_EQ(RunBinary(SMOKE_CLIENT_EXAMPLE_BINARY, "").exit_code, 2);
}

}  // namespace
}  // namespace smoke::client
