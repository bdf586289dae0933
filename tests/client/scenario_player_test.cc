// ScenarioPlayer (client/scenario_player.h) on a fake clock: its polls and its stall timeout run
// on PlaybackOptions::clock, so a minute of stall is checked without a minute of waiting.
#include "client/scenario_player.h"

#include <atomic>
#include <cstdio>
#include <thread>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "client/connection.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/server/test_server.h"
#include "tests/support/fake_clock.h"

namespace smoke::testing {
namespace {

using ::testing::HasSubstr;

TEST(ScenarioPlayerTest, StallTimeoutRunsOnThePlayersClock) {
  // The server's clock never moves: the room is running (not paused) but never steps.
  FakeClock server_clock;
  TestServerOptions server_options;
  server_options.clock = &server_clock;
  TestServer server(server_options);
  client::ConnectionOptions options;
  options.address = server.address();
  options.insecure = true;
  options.token = kInstructorToken;
  absl::StatusOr<client::Connection> connection = client::Connection::Open(options);
  ASSERT_TRUE(connection.ok()) << connection.status();

  FakeClock player_clock;
  client::PlaybackOptions playback;
  playback.room_id = "stalled";
  playback.duration_s = 10.0;
  playback.stall_timeout = absl::Seconds(60);
  playback.clock = &player_clock;
  std::FILE* sink = std::tmpfile();
  ASSERT_NE(sink, nullptr);
  client::ScenarioPlayer player(*connection, SmallScenario(), playback, sink);
  // Each time the player sleeps between polls, its clock jumps by the longest poll interval.
  std::atomic<bool> done{false};
  std::thread advancer([&] {
    while (!done.load()) {
      if (player_clock.AwaitWaiters(1, absl::Milliseconds(10))) {
        player_clock.Advance(playback.max_poll_interval);
      }
    }
  });
  const absl::StatusOr<client::PlaybackReport> report = player.Run();
  done.store(true);
  advancer.join();
  std::fclose(sink);
  EXPECT_EQ(report.status().code(), absl::StatusCode::kDeadlineExceeded) << report.status();
  EXPECT_THAT(report.status().message(), HasSubstr("stuck at 0.000 s"));
  EXPECT_EQ(RoomStatusOf(*server.Stub(), "stalled").tick(), 0u);
}

}  // namespace
}  // namespace smoke::testing
