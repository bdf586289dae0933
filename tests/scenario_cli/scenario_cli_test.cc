// smoke-scenario end to end: the real binary (run as a child process) against a real in-process
// smoke-server on a loopback port (tests/server/test_server.h), plus the playback library
// (client/scenario_player.h) driven directly.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "client/connection.h"
#include "client/scenario_check.h"
#include "client/scenario_player.h"
#include "gmock/gmock.h"
#include "google/protobuf/text_format.h"
#include "gtest/gtest.h"
#include "tests/scenario_cli/run_command.h"
#include "tests/server/test_server.h"

namespace smoke::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// Runs smoke-scenario with `args`; SMOKE_TOKEN is cleared so only --token_file counts.
CommandResult RunTool(const std::vector<std::string>& args) {
  return RunCommand(SMOKE_SCENARIO_BIN, args, "env -u SMOKE_TOKEN");
}

std::string SourcePath(const std::string& relative) {
  return (std::filesystem::path(SMOKE_SOURCE_DIR) / relative).string();
}

std::string ToText(const smoke::v1::Scenario& scenario) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(scenario, &text);
  return text;
}

// SmallScenario (2 m cube, bare sources f1 burning and f2 not, door closed) with five events
// that leave a visible end state: f2 burning, f1 out, the door open.
smoke::v1::Scenario PlaybackScenario() {
  smoke::v1::Scenario scenario = SmallScenario();
  scenario.set_name("playback");
  scenario.clear_events();
  auto add = [&scenario](double t) {
    smoke::v1::Event* event = scenario.add_events();
    event->set_time_s(t);
    return event;
  };
  add(0.0)->mutable_ignite_fire()->set_fire("f2");
  smoke::v1::ChangeFire* change = add(0.5)->mutable_change_fire();
  change->set_fire("f1");
  change->set_emission_particles_per_s(4000);
  add(1.0)->mutable_set_opening()->set_opening("door");  // close (already closed)
  smoke::v1::SetOpening* open = add(1.0)->mutable_set_opening();
  open->set_opening("door");
  open->set_open(true);
  add(2.0)->mutable_extinguish_fire()->set_fire("f1");
  return scenario;
}

struct EventLine {
  int index;
  double due_s;
  double applied_s;
};

// "event N at T s: ..., applied at sim time T' s" (or "passed on the server at sim time").
// Parsed by hand rather than with <regex>: GCC 12's <regex> trips -Wmaybe-uninitialized (a
// false positive inside libstdc++) in the -O1 sanitizer builds, and -Werror makes that fatal.
std::optional<EventLine> ParseEventLine(absl::string_view line) {
  const size_t start = line.find("event ");
  if (start == absl::string_view::npos) return std::nullopt;
  line.remove_prefix(start + std::strlen("event "));
  const size_t at = line.find(" at ");
  const size_t colon = line.find(" s: ");
  const size_t sim = line.rfind("at sim time ");
  if (at == absl::string_view::npos || colon == absl::string_view::npos || colon < at ||
      sim == absl::string_view::npos || sim < colon) {
    return std::nullopt;
  }
  absl::string_view applied = line.substr(sim + std::strlen("at sim time "));
  const size_t unit = applied.find(" s");
  if (unit == absl::string_view::npos) return std::nullopt;
  EventLine event;
  if (!absl::SimpleAtoi(line.substr(0, at), &event.index) ||
      !absl::SimpleAtod(line.substr(at + 4, colon - at - 4), &event.due_s) ||
      !absl::SimpleAtod(applied.substr(0, unit), &event.applied_s)) {
    return std::nullopt;
  }
  return event;
}

std::vector<EventLine> EventLines(const std::string& output) {
  std::vector<EventLine> lines;
  for (absl::string_view line : absl::StrSplit(output, '\n')) {
    if (std::optional<EventLine> event = ParseEventLine(line)) lines.push_back(*event);
  }
  return lines;
}

smoke::v1::RoomStatus StatusOf(smoke::v1::SmokeService::Stub& stub, const std::string& room) {
  smoke::v1::GetRoomStatusRequest request;
  request.set_room_id(room);
  smoke::v1::RoomStatus status;
  const grpc::Status rpc = stub.GetRoomStatus(Context().get(), request, &status);
  EXPECT_TRUE(rpc.ok()) << rpc.error_message();
  return status;
}

bool FireBurning(const smoke::v1::RoomStatus& status, const std::string& fire) {
  for (const auto& f : status.fires()) {
    if (f.name() == fire) return f.burning();
  }
  ADD_FAILURE() << "no fire " << fire;
  return false;
}

bool OpeningOpen(const smoke::v1::RoomStatus& status, const std::string& opening) {
  for (const auto& o : status.openings()) {
    if (o.name() == opening) return o.open();
  }
  ADD_FAILURE() << "no opening " << opening;
  return false;
}

// ---- check ----------------------------------------------------------------------------------

TEST(ScenarioCliCheck, EveryShippedScenarioValidates) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(SourcePath("scenarios"))) {
    if (entry.path().extension() == ".textproto") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 6u);  // closed-room, door-room, the two FDS cases, kitchen, hall
  std::vector<std::string> args = {"check"};
  args.insert(args.end(), files.begin(), files.end());
  const CommandResult result = RunTool(args);
  EXPECT_EQ(result.exit_code, 0) << result.output;
  for (const std::string& file : files) {
    EXPECT_THAT(result.output, HasSubstr(absl::StrCat(file, ": ok: "))) << file;
  }
  EXPECT_THAT(result.output,
              HasSubstr("room 4 x 2.5 x 3 m, 32 x 20 x 24 = 15360 cells of 0.125 m, 1 fire, "
                        "2 openings, 2 events (last at 150 s), 3 probes, duration 210 s"));
  EXPECT_THAT(result.output, HasSubstr("room 30 x 8 x 20 m, 60 x 16 x 40 = 38400 cells of 0.5 m"));
  EXPECT_THAT(result.output, Not(HasSubstr(": warning: "))) << result.output;
}

TEST(ScenarioCliCheck, ParseErrorsGiveFileLineAndColumnAndExitOne) {
  TempDir dir;
  const std::string bad = dir.Write("bad.textproto", "name: \"x\"\nroom {\n  colour: 1\n}\n");
  const std::string good = SourcePath("scenarios/closed-room.textproto");
  const CommandResult result = RunTool({"check", bad, good});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_THAT(result.output, HasSubstr(absl::StrCat(bad, ":3:3: ")));
  EXPECT_THAT(result.output, HasSubstr("colour"));
  EXPECT_THAT(result.output, HasSubstr(absl::StrCat(good, ": ok: ")));  // the others still run
}

TEST(ScenarioCliCheck, ValidationErrorGivesTheFieldPath) {
  TempDir dir;
  smoke::v1::Scenario scenario = SmallScenario();
  scenario.mutable_fires(1)->mutable_position_m()->set_x(7.5);  // outside the 2 m room
  const std::string file = dir.Write("outside.textproto", ToText(scenario));
  const CommandResult result = RunTool({"check", file});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_THAT(result.output, HasSubstr(absl::StrCat(file, ": fires[1].position_m")));
  EXPECT_THAT(result.output, Not(HasSubstr(": ok: ")));
}

TEST(ScenarioCliCheck, ASpaceNoSmokeCanReachIsAWarningNotAnError) {
  TempDir dir;
  smoke::v1::Scenario scenario = SmallScenario();
  // Two spaces of the 2 m room, x 0-1 and 1.25-2, the cell column between them wall and no
  // opening through it; the fires and probes in the first.
  smoke::v1::Room* room = scenario.mutable_room();
  testing::AddSpanSpace(room, "west", 0.0, 1.0);
  testing::AddSpanSpace(room, "east", 1.25, 2.0);
  room->clear_openings();
  for (smoke::v1::Fire& fire : *scenario.mutable_fires()) fire.mutable_position_m()->set_x(0.5);
  for (smoke::v1::Probe& probe : *scenario.mutable_probes()) probe.mutable_position_m()->set_x(0.5);
  scenario.clear_events();
  const std::string file = dir.Write("sealed.textproto", ToText(scenario));
  const CommandResult result = RunTool({"check", file});
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr(absl::StrCat(file, ": ok: ")));
  EXPECT_THAT(result.output,
              HasSubstr(absl::StrCat(file, ": warning: room.spaces[1]: \"east\": no fire")));
  EXPECT_THAT(result.output, Not(HasSubstr("room.spaces[0]")));
}

TEST(ScenarioCliCheck, MissingFileIsNamed) {
  const CommandResult result = RunTool({"check", "/nonexistent/scenario.textproto"});
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_THAT(result.output, HasSubstr("/nonexistent/scenario.textproto"));
}

TEST(ScenarioCliCheck, UsageErrorsExitTwo) {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {}, {"frob"}, {"check"}, {"check", "--no_such_flag", "x"},
           {"run", "--time_scale=fast", "x"}, {"run"}, {"run", "a", "b"},
           {"run", SourcePath("scenarios/closed-room.textproto"), "--time_scale=-1"},
           {"run", SourcePath("scenarios/closed-room.textproto"), "--room=bad id"}}) {
    const CommandResult result = RunTool(args);
    EXPECT_EQ(result.exit_code, 2) << absl::StrJoin(args, " ") << "\n" << result.output;
    EXPECT_THAT(result.output, HasSubstr("smoke-scenario: ")) << absl::StrJoin(args, " ");
  }
}

TEST(ScenarioCliCheck, HelpDocumentsCommandsFlagsAndExitCodes) {
  const CommandResult result = RunTool({"--help"});
  for (const char* text : {"smoke-scenario check FILE...", "smoke-scenario run FILE",
                           "--server_side", "--duration_s", "--delete", "--token_file",
                           "--insecure", "Exit status"}) {
    EXPECT_THAT(result.output, HasSubstr(text));
  }
}

TEST(ScenarioCliCheck, SplitsEveryParseProblemOntoItsOwnLine) {
  const std::vector<std::string> lines = smoke::client::SplitScenarioErrors(
      "a.txt:1:2: first; with a semicolon; a.txt:3:4: second", "a.txt");
  EXPECT_THAT(lines, ::testing::ElementsAre("a.txt:1:2: first; with a semicolon",
                                            "a.txt:3:4: second"));
}

// ---- run ------------------------------------------------------------------------------------

class ScenarioCliRun : public ::testing::Test {
 protected:
  void SetUp() override {
    token_file_ = dir_.Write("token", absl::StrCat("# instructor\n", kInstructorToken, "\n"));
    scenario_file_ = dir_.Write("playback.textproto", ToText(PlaybackScenario()));
  }
  std::vector<std::string> RunArgs(const std::string& room, std::vector<std::string> extra) {
    std::vector<std::string> args = {"run", scenario_file_, "--server", server_.address(),
                                     "--insecure", "--token_file", token_file_, "--room", room,
                                     "--time_scale", "10", "--duration_s", "3",
                                     "--progress_every_s", "1"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }

  TempDir dir_;
  TestServer server_;
  std::string token_file_;
  std::string scenario_file_;
};

// Every event of PlaybackScenario once, in order, none before its time.
void ExpectEveryEventOnceInOrder(const std::string& output) {
  const smoke::v1::Scenario scenario = PlaybackScenario();
  const std::vector<EventLine> lines = EventLines(output);
  ASSERT_EQ(lines.size(), static_cast<size_t>(scenario.events_size())) << output;
  double previous_s = 0.0;
  for (size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i].index, static_cast<int>(i)) << output;
    EXPECT_DOUBLE_EQ(lines[i].due_s, scenario.events(static_cast<int>(i)).time_s());
    EXPECT_GE(lines[i].applied_s, lines[i].due_s) << "event " << i << " early\n" << output;
    EXPECT_GE(lines[i].applied_s, previous_s);
    previous_s = lines[i].applied_s;
  }
}

// No event more than `max_late_s` of simulated time after its due time.
void ExpectEveryEventWithin(const std::string& output, double max_late_s) {
  for (const EventLine& line : EventLines(output)) {
    EXPECT_LE(line.applied_s, line.due_s + max_late_s) << "event " << line.index << "\n"
                                                       << output;
  }
}

TEST_F(ScenarioCliRun, ClientSidePlaysEveryEventOnceInOrderAtOrAfterItsTime) {
  const CommandResult result = RunTool(RunArgs("client-side", {}));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  ExpectEveryEventOnceInOrder(result.output);
  EXPECT_THAT(result.output, HasSubstr("client-side playback"));
  EXPECT_THAT(result.output, HasSubstr("applied at sim time"));
  EXPECT_THAT(result.output, HasSubstr("done: 5 of 5 events played"));
  EXPECT_THAT(result.output, HasSubstr("layer_m"));
  EXPECT_THAT(result.output, HasSubstr("vis_p1"));  // the probe at 1.8 m is at head height
  // The events reached the room: f2 was ignited, f1 put out, the door closed then opened.
  auto stub = server_.Stub();
  const smoke::v1::RoomStatus status = StatusOf(*stub, "client-side");
  EXPECT_GE(status.sim_time_s(), 3.0);
  EXPECT_TRUE(FireBurning(status, "f2"));
  EXPECT_FALSE(FireBurning(status, "f1"));
  EXPECT_TRUE(OpeningOpen(status, "door"));
}

// The timing half of the test above, on its own so that a sanitizer build, whose server cannot
// step this room at 10x real time, can leave it out (tests/sanitizers/asan-exclude.txt).
TEST_F(ScenarioCliRun, ClientSideAppliesEveryEventPromptlyAtTimeScale10) {
  const CommandResult result = RunTool(RunArgs("client-side", {}));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  ExpectEveryEventOnceInOrder(result.output);
  // At time scale 10 a poll lands within a few wall milliseconds of the due time and the RPC
  // takes a few more; 1.5 s of simulated time (150 ms of wall time) leaves room for a loaded
  // machine.
  ExpectEveryEventWithin(result.output, 1.5);
}

TEST_F(ScenarioCliRun, ServerSideHandsTheEventsToTheServer) {
  const CommandResult result = RunTool(RunArgs("server-side", {"--server_side", "--delete"}));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  // Seen passed by the poll: within one poll interval (200 ms wall, 2 s simulated) at most.
  ExpectEveryEventOnceInOrder(result.output);
  ExpectEveryEventWithin(result.output, 2.0);
  EXPECT_THAT(result.output, HasSubstr("server-side playback"));
  EXPECT_THAT(result.output, HasSubstr("passed on the server"));
  EXPECT_THAT(result.output, HasSubstr("deleted room server-side"));
  auto stub = server_.Stub();
  smoke::v1::GetRoomRequest request;
  request.set_room_id("server-side");
  smoke::v1::RoomInfo info;
  EXPECT_EQ(stub->GetRoom(Context().get(), request, &info).error_code(), grpc::NOT_FOUND);
}

TEST_F(ScenarioCliRun, InterruptDeletesTheRoomAndExits130) {
  std::vector<std::string> args = RunArgs("interrupted", {"--delete"});
  args[12] = "1000";  // --duration_s: far beyond the interrupt
  std::string script = absl::StrCat("env -u SMOKE_TOKEN ", ShellQuote(SMOKE_SCENARIO_BIN));
  for (const std::string& arg : args) absl::StrAppend(&script, " ", ShellQuote(arg));
  absl::StrAppend(&script, " & pid=$!; sleep 1.5; kill -INT $pid; wait $pid");
  const CommandResult result = RunCommand("/bin/sh", {"-c", script});
  EXPECT_EQ(result.exit_code, 130) << result.output;
  EXPECT_THAT(result.output, HasSubstr("smoke-scenario: interrupted at sim time"));
  EXPECT_THAT(result.output, HasSubstr("deleted room interrupted"));
  auto stub = server_.Stub();
  smoke::v1::GetRoomRequest request;
  request.set_room_id("interrupted");
  smoke::v1::RoomInfo info;
  EXPECT_EQ(stub->GetRoom(Context().get(), request, &info).error_code(), grpc::NOT_FOUND);
}

TEST_F(ScenarioCliRun, UnknownServerFailsWithUnavailable) {
  std::vector<std::string> args = RunArgs("nowhere", {});
  args[3] = "127.0.0.1:1";  // --server: nothing listens on port 1
  const CommandResult result = RunTool(args);
  EXPECT_EQ(result.exit_code, 3) << result.output;
  EXPECT_THAT(result.output, HasSubstr("smoke-scenario: UNAVAILABLE: CreateRoom: "));
}

TEST_F(ScenarioCliRun, BadTokenFailsWithUnauthenticated) {
  token_file_ = dir_.Write("wrong-token", "not-a-known-token-0123456789\n");
  const CommandResult result = RunTool(RunArgs("bad-token", {}));
  EXPECT_EQ(result.exit_code, 3) << result.output;
  EXPECT_THAT(result.output, HasSubstr("smoke-scenario: UNAUTHENTICATED: CreateRoom: "));
}

TEST_F(ScenarioCliRun, ObserverTokenFailsWithPermissionDenied) {
  token_file_ = dir_.Write("observer-token", absl::StrCat(kObserverToken, "\n"));
  const CommandResult result = RunTool(RunArgs("observer", {}));
  EXPECT_EQ(result.exit_code, 3) << result.output;
  EXPECT_THAT(result.output, HasSubstr("PERMISSION_DENIED: CreateRoom: "));
}

TEST_F(ScenarioCliRun, RoomInUseFailsWithAlreadyExists) {
  auto stub = server_.Stub();
  CreateRoom(*stub, "taken", SmallScenario());
  const CommandResult result = RunTool(RunArgs("taken", {}));
  EXPECT_EQ(result.exit_code, 3) << result.output;
  EXPECT_THAT(result.output, HasSubstr("ALREADY_EXISTS: CreateRoom: "));
}

TEST_F(ScenarioCliRun, InvalidScenarioExitsOneBeforeConnecting) {
  const std::string bad = dir_.Write("bad.textproto", "room { size_m { x: -1 } }\n");
  std::vector<std::string> args = RunArgs("invalid", {});
  args[1] = bad;
  const CommandResult result = RunTool(args);
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_THAT(result.output, HasSubstr(absl::StrCat(bad, ": room.size_m.x")));
}

// ---- the playback library -------------------------------------------------------------------

TEST(ScenarioCliPlayer, ReportsEachEventWithTheSimTimeItTookEffect) {
  TestServer server;
  smoke::client::ConnectionOptions options;
  options.address = server.address();
  options.insecure = true;
  options.token = kInstructorToken;
  absl::StatusOr<smoke::client::Connection> connection = smoke::client::Connection::Open(options);
  ASSERT_TRUE(connection.ok()) << connection.status();
  smoke::client::PlaybackOptions playback;
  playback.room_id = "library";
  playback.time_scale = 10.0;
  playback.duration_s = 2.5;
  playback.progress_every_s = 1.0;
  playback.delete_room = true;
  std::FILE* sink = std::tmpfile();
  ASSERT_NE(sink, nullptr);
  smoke::client::ScenarioPlayer player(*connection, PlaybackScenario(), playback, sink);
  absl::StatusOr<smoke::client::PlaybackReport> report = player.Run();
  std::fclose(sink);
  ASSERT_TRUE(report.ok()) << report.status();
  ASSERT_EQ(report->events.size(), 5u);
  for (size_t i = 0; i < report->events.size(); ++i) {
    EXPECT_EQ(report->events[i].index, static_cast<int>(i));
    EXPECT_GE(report->events[i].applied_s, report->events[i].due_s);
  }
  EXPECT_DOUBLE_EQ(report->events[0].applied_s, 0.0);  // t = 0 events run before the first step
  EXPECT_GE(report->last_status.sim_time_s(), 2.5);
  EXPECT_TRUE(report->deleted);
  EXPECT_EQ(report->room.room_id(), "library");
  EXPECT_EQ(report->room.nx(), 8u);
}

TEST(ScenarioCliPlayer, DefaultsAndDescriptions) {
  smoke::v1::Scenario scenario = PlaybackScenario();
  EXPECT_DOUBLE_EQ(smoke::client::DefaultDurationS(scenario), 62.0);
  scenario.clear_events();
  EXPECT_DOUBLE_EQ(smoke::client::DefaultDurationS(scenario), 60.0);
  scenario.set_name("Kitchen fire #2");
  EXPECT_EQ(smoke::client::DefaultRoomId(scenario), "Kitchen-fire--2");
  const smoke::v1::Scenario events = PlaybackScenario();
  EXPECT_EQ(smoke::client::DescribeEvent(events.events(0)), "ignite f2");
  EXPECT_EQ(smoke::client::DescribeEvent(events.events(1)),
            "change f1 emission_particles_per_s=4000");
  EXPECT_EQ(smoke::client::DescribeEvent(events.events(2)), "close door");
  EXPECT_EQ(smoke::client::DescribeEvent(events.events(3)), "open door");
  EXPECT_EQ(smoke::client::DescribeEvent(events.events(4)), "extinguish f1");
}

}  // namespace
}  // namespace smoke::testing
