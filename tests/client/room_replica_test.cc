// RoomReplica and FrameSubscription against a real in-process smoke-server on loopback.
#include "client/room_replica.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "gtest/gtest.h"
#include "server/service/service_log.h"
#include "server/service/smoke_server.h"
#include "tests/server/test_server.h"
#include "tests/support/status_matchers.h"

namespace smoke::client {
namespace {

using ::smoke::testing::kInstructorToken;
using ::smoke::testing::kObserverToken;
using ::smoke::testing::StatusIs;

Connection Connect(const std::string& address, const std::string& token = kObserverToken) {
  ConnectionOptions options;
  options.address = address;
  options.insecure = true;
  options.token = token;
  absl::StatusOr<Connection> connection = Connection::Open(options);
  EXPECT_TRUE(connection.ok()) << connection.status();
  return *connection;
}

RoomReplicaOptions AllChannels(const std::string& room, double rate_hz = 10.0) {
  RoomReplicaOptions options;
  options.subscription.request = testing::SubscribeRequest(
      room, {smoke::v1::CHANNEL_GRID, smoke::v1::CHANNEL_PARTICLES, smoke::v1::CHANNEL_METRICS},
      rate_hz);
  // A budget the stream fits whole: at the default 1000 kbit/s the server may send particles
  // in every other frame only (docs/codec.md, "Bandwidth budget"), and these tests check that
  // every snapshot holds all three parts of one tick.
  options.subscription.request.set_max_kbit_per_s(16000);
  options.subscription.reconnect.initial_backoff = absl::Milliseconds(50);
  options.subscription.reconnect.max_backoff = absl::Milliseconds(500);
  options.subscription.jitter_seed = 11;
  return options;
}

// The checks every snapshot must pass: its parts belong to one tick of one room.
void ExpectConsistent(const RoomSnapshot& snapshot) {
  const codec::DecodedFrame& frame = snapshot.frame;
  ASSERT_TRUE(frame.has_grid);
  ASSERT_TRUE(frame.has_particles);
  const smoke::v1::ParticleCounts& counts = frame.metrics.particles();
  EXPECT_EQ(frame.particles.alive, static_cast<uint64_t>(counts.alive())) << "tick " << frame.tick;
  EXPECT_EQ(frame.particles.size(), static_cast<size_t>(counts.sent())) << "tick " << frame.tick;
  EXPECT_LE(frame.grid.keyframe_tick, frame.tick);
  EXPECT_LE(frame.particles.keyframe_tick, frame.tick);
  // Every alive particle is counted in the grid (full resolution, whole room), each cell within
  // the bound the encoder states.
  double sum = 0.0;
  for (float v : frame.grid.values) sum += static_cast<double>(v);
  const double bound = frame.grid.max_abs_error * static_cast<double>(frame.grid.values.size());
  EXPECT_NEAR(sum, static_cast<double>(counts.alive()), bound + 1e-6) << "tick " << frame.tick;
  EXPECT_NEAR(frame.time_s, static_cast<double>(frame.tick) * 0.05, 1e-6);  // the scenario's dt
}

TEST(ClientRoomReplicaTest, SnapshotHoldsGridParticlesAndMetricsOfOneTick) {
  testing::TestServer server;
  auto stub = server.Stub();
  testing::CreateRoom(*stub, "r", testing::SmallScenario(), 5.0);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<RoomReplica> replica,
                             RoomReplica::Start(Connect(server.address()), AllChannels("r")));
  EXPECT_EQ(replica->Snapshot(), nullptr);
  uint64_t sequence = 0;
  uint64_t last_tick = 0;
  for (int i = 0; i < 15; ++i) {
    std::shared_ptr<const RoomSnapshot> snapshot =
        replica->WaitForSnapshot(sequence, absl::Seconds(20));
    ASSERT_NE(snapshot, nullptr) << "no snapshot after " << sequence;
    EXPECT_GT(snapshot->sequence, sequence);
    EXPECT_EQ(snapshot->frame.room_id, "r");
    EXPECT_EQ(snapshot->stream_epoch, 0u);
    if (i > 0) {
      EXPECT_GT(snapshot->frame.tick, last_tick);
    }
    ExpectConsistent(*snapshot);
    sequence = snapshot->sequence;
    last_tick = snapshot->frame.tick;
  }
  EXPECT_GT(last_tick, 0u);
  // The alive count grows as the fire emits, so the snapshot is not one frame repeated.
  const ReplicaStats stats = replica->Stats();
  EXPECT_EQ(stats.stream.state, ConnectionState::kStreaming);
  EXPECT_EQ(stats.undecodable, 0u);
  EXPECT_EQ(stats.awaiting_keyframe, 0u);  // the server's first frame is a keyframe
  EXPECT_EQ(stats.stream.frames, stats.snapshots);
  EXPECT_GE(stats.snapshots, 15u);

  // A snapshot the game still holds outlives the replica, unchanged.
  std::shared_ptr<const RoomSnapshot> held = replica->Snapshot();
  const uint64_t held_tick = held->frame.tick;
  const std::vector<float> held_values = held->frame.grid.values;
  replica.reset();
  EXPECT_EQ(held->frame.tick, held_tick);
  EXPECT_EQ(held->frame.grid.values, held_values);
  ExpectConsistent(*held);
}

TEST(ClientRoomReplicaTest, RenderThreadNeverWaitsForTheNetworkThread) {
  testing::TestServer server;
  auto stub = server.Stub();
  testing::CreateRoom(*stub, "r", testing::SmallScenario(), 5.0);
  RoomReplicaOptions options = AllChannels("r", 20.0);
  absl::Notification network_blocked;
  absl::Notification release_network;
  std::atomic<int> frames{0};
  // The raw-frame observer runs on the network thread: block it in the middle of the 4th frame.
  options.on_frame = [&](const smoke::v1::SubscribeResponse&, absl::Time) {
    if (++frames == 4) {
      network_blocked.Notify();
      release_network.WaitForNotificationWithTimeout(absl::Seconds(60));
    }
  };
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<RoomReplica> replica,
                             RoomReplica::Start(Connect(server.address()), options));
  ASSERT_TRUE(network_blocked.WaitForNotificationWithTimeout(absl::Seconds(20)));

  // Phase 1: the network thread is stuck; a render loop must still get its snapshot at once.
  absl::Notification render_done;
  absl::Duration worst = absl::ZeroDuration();
  uint64_t sequence_seen = 0;
  std::thread render([&] {
    for (int i = 0; i < 200'000; ++i) {
      const absl::Time t0 = absl::Now();
      std::shared_ptr<const RoomSnapshot> snapshot = replica->Snapshot();
      worst = std::max(worst, absl::Now() - t0);
      if (snapshot != nullptr) sequence_seen = snapshot->sequence;
    }
    render_done.Notify();
  });
  const bool finished = render_done.WaitForNotificationWithTimeout(absl::Seconds(20));
  release_network.Notify();
  render.join();
  ASSERT_TRUE(finished) << "Snapshot() waited for the blocked network thread";
  EXPECT_EQ(sequence_seen, 3u);  // frames 1-3 were published, the 4th is still in the callback
  std::printf("Snapshot() with the network thread blocked: worst of 200k calls %s\n",
              absl::FormatDuration(worst).c_str());

  // Phase 2: snapshots in a tight loop while frames arrive: each one whole, ticks only forward.
  std::vector<absl::Duration> latencies;
  latencies.reserve(4'000'000);
  uint64_t last_tick = 0;
  uint64_t distinct = 0;
  const uint64_t start_sequence = sequence_seen;
  const absl::Time end = absl::Now() + absl::Seconds(2);
  while (absl::Now() < end) {
    const absl::Time t0 = absl::Now();
    std::shared_ptr<const RoomSnapshot> snapshot = replica->Snapshot();
    latencies.push_back(absl::Now() - t0);
    ASSERT_NE(snapshot, nullptr);
    ASSERT_GE(snapshot->frame.tick, last_tick);
    if (snapshot->sequence != sequence_seen) {
      ++distinct;
      sequence_seen = snapshot->sequence;
      ExpectConsistent(*snapshot);
    }
    last_tick = snapshot->frame.tick;
  }
  EXPECT_GE(distinct, 5u) << "frames kept arriving while the loop ran";
  EXPECT_GT(sequence_seen, start_sequence);
  std::sort(latencies.begin(), latencies.end());
  std::printf("Snapshot() while frames arrive: %zu calls, %llu new snapshots, p50 %s, p99.9 %s, "
              "max %s\n",
              latencies.size(), static_cast<unsigned long long>(distinct),
              absl::FormatDuration(latencies[latencies.size() / 2]).c_str(),
              absl::FormatDuration(latencies[latencies.size() * 999 / 1000]).c_str(),
              absl::FormatDuration(latencies.back()).c_str());
  EXPECT_EQ(replica->Stats().undecodable, 0u);
}

service::SmokeServerOptions InsecureServer(int port) {
  service::SmokeServerOptions options;
  options.listen_address = "127.0.0.1:" + std::to_string(port);
  options.insecure = true;
  options.sim.default_backend = smoke::v1::BACKEND_CPU;
  options.limits.max_time_scale = 50.0;
  options.shutdown_grace = absl::Milliseconds(200);
  return options;
}

TEST(ClientRoomReplicaTest, ReconnectsAfterServerRestartAndResyncsAtTheKeyframe) {
  service::SetLogQuiet(std::getenv("SMOKE_TEST_LOG") == nullptr);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<service::SmokeServer> first,
                             service::SmokeServer::Start(InsecureServer(0)));
  const int port = first->port();
  const std::string address = first->address();
  auto stub = smoke::v1::SmokeService::NewStub(
      grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  testing::CreateRoom(*stub, "r", testing::SmallScenario(), 10.0);

  RoomReplicaOptions options = AllChannels("r");
  options.subscription.reconnect.initial_backoff = absl::Milliseconds(300);
  options.subscription.reconnect.max_backoff = absl::Seconds(2);
  options.subscription.reconnect.jitter = 0.2;
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<RoomReplica> replica,
                             RoomReplica::Start(Connect(address), options));
  std::shared_ptr<const RoomSnapshot> before = replica->WaitForSnapshot(10, absl::Seconds(20));
  ASSERT_NE(before, nullptr);
  ASSERT_EQ(before->stream_epoch, 0u);
  EXPECT_GT(before->frame.time_s, 0.4);

  // The server goes away: the stream drops and the attempts fail (connection refused).
  first->Shutdown();
  first.reset();
  const absl::Time deadline = absl::Now() + absl::Seconds(20);
  while (replica->Stats().stream.failed_attempts < 1 && absl::Now() < deadline) {
    absl::SleepFor(absl::Milliseconds(2));
  }
  ReplicaStats down = replica->Stats();
  ASSERT_GE(down.stream.failed_attempts, 1u);
  EXPECT_EQ(down.stream.state, ConnectionState::kReconnecting);
  EXPECT_EQ(down.stream.reconnects, 0u);
  EXPECT_EQ(down.stream.last_error.code(), absl::StatusCode::kUnavailable)
      << down.stream.last_error;
  // While down, the render thread keeps the last snapshot of the old stream.
  ASSERT_NE(replica->Snapshot(), nullptr);
  EXPECT_EQ(replica->Snapshot()->stream_epoch, 0u);

  // The next attempt is at least 300 ms x 2 x 0.8 away: restart on the same port and recreate
  // the room well inside it (its clock starts again at t = 0).
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<service::SmokeServer> second,
                             service::SmokeServer::Start(InsecureServer(port)));
  auto stub2 = smoke::v1::SmokeService::NewStub(
      grpc::CreateChannel(second->address(), grpc::InsecureChannelCredentials()));
  testing::CreateRoom(*stub2, "r", testing::SmallScenario(), 1.0);

  std::shared_ptr<const RoomSnapshot> after;
  const absl::Time resync_deadline = absl::Now() + absl::Seconds(20);
  uint64_t sequence = replica->Snapshot()->sequence;
  while (absl::Now() < resync_deadline) {
    std::shared_ptr<const RoomSnapshot> s = replica->WaitForSnapshot(sequence, absl::Seconds(1));
    if (s == nullptr) continue;
    sequence = s->sequence;
    if (s->stream_epoch == 1) {
      after = s;
      break;
    }
  }
  ASSERT_NE(after, nullptr) << replica->Stats().stream.last_error;
  // From the new server: its room restarted, so time went back; decoded from its own keyframe.
  EXPECT_LT(after->frame.tick, before->frame.tick + 1000);
  EXPECT_LT(after->frame.time_s, 1.0);
  EXPECT_TRUE(after->frame.keyframe);  // the first frame of the new stream resynced it
  ExpectConsistent(*after);
  const ReplicaStats up = replica->Stats();
  EXPECT_EQ(up.stream.state, ConnectionState::kStreaming);
  EXPECT_EQ(up.stream.reconnects, 1u);
  EXPECT_EQ(up.stream.streams, 2u);
  EXPECT_EQ(up.undecodable, 0u);
  EXPECT_EQ(up.awaiting_keyframe, 0u);
  second->Shutdown();
}

TEST(ClientRoomReplicaTest, PermanentErrorsStopWithoutRetrying) {
  testing::TestServer server;
  auto stub = server.Stub();
  testing::CreateRoom(*stub, "r", testing::SmallScenario(), 5.0);
  struct Case {
    std::string name;
    std::string room;
    std::string token;
    uint32_t lod;
    absl::StatusCode code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"unknown room", "nope", kObserverToken, 0, absl::StatusCode::kNotFound, "nope"},
      {"no token", "r", "", 0, absl::StatusCode::kUnauthenticated, ""},
      {"unknown token", "r", "not-a-known-token-123456", 0, absl::StatusCode::kUnauthenticated,
       ""},
      {"bad request", "r", kObserverToken, 7, absl::StatusCode::kInvalidArgument, "lod"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    RoomReplicaOptions options = AllChannels(c.room);
    options.subscription.request.set_lod(c.lod);
    options.subscription.reconnect.initial_backoff = absl::Milliseconds(10);
    SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<RoomReplica> replica,
                               RoomReplica::Start(Connect(server.address(), c.token), options));
    EXPECT_THAT(replica->Wait(absl::Seconds(20)), StatusIs(c.code, c.message));
    const ReplicaStats stats = replica->Stats();
    EXPECT_EQ(stats.stream.state, ConnectionState::kFailed);
    EXPECT_EQ(stats.stream.failed_attempts, 1u) << "retried a permanent error";
    EXPECT_EQ(stats.stream.frames, 0u);
    EXPECT_EQ(replica->Snapshot(), nullptr);
  }

  // A room deleted under a live stream ends it with NOT_FOUND, not a reconnect loop.
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<RoomReplica> replica,
                             RoomReplica::Start(Connect(server.address()), AllChannels("r")));
  ASSERT_NE(replica->WaitForSnapshot(0, absl::Seconds(20)), nullptr);
  smoke::v1::DeleteRoomRequest del;
  del.set_room_id("r");
  smoke::v1::DeleteRoomResponse deleted;
  ASSERT_TRUE(stub->DeleteRoom(testing::Context(kInstructorToken).get(), del, &deleted).ok());
  EXPECT_THAT(replica->Wait(absl::Seconds(20)), StatusIs(absl::StatusCode::kNotFound, ""));
  EXPECT_EQ(replica->Stats().stream.reconnects, 0u);
  EXPECT_NE(replica->Snapshot(), nullptr);  // the last good snapshot stays readable
}

TEST(ClientRoomReplicaTest, GivesUpAfterMaxAttemptsWithTheLastError) {
  // A port with nothing listening: every attempt is refused at once.
  int port = 0;
  {
    SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<service::SmokeServer> probe,
                               service::SmokeServer::Start(InsecureServer(0)));
    port = probe->port();
    probe->Shutdown();
  }
  RoomReplicaOptions options = AllChannels("r");
  options.subscription.reconnect.initial_backoff = absl::Milliseconds(20);
  options.subscription.reconnect.max_backoff = absl::Milliseconds(40);
  options.subscription.reconnect.max_attempts = 3;
  const absl::Time start = absl::Now();
  SMOKE_ASSERT_OK_AND_ASSIGN(
      std::unique_ptr<RoomReplica> replica,
      RoomReplica::Start(Connect("127.0.0.1:" + std::to_string(port)), options));
  EXPECT_THAT(replica->Wait(absl::Seconds(30)),
              StatusIs(absl::StatusCode::kUnavailable, "gave up after 3 failed attempts"));
  EXPECT_EQ(replica->Stats().stream.failed_attempts, 3u);
  EXPECT_EQ(replica->Stats().stream.state, ConnectionState::kFailed);
  // Refused dials fail fast: no connect timeout (5 s) was waited out.
  EXPECT_LT(absl::Now() - start, absl::Seconds(4));
}

TEST(ClientRoomReplicaTest, StatsCountFramesBytesAndRates) {
  testing::TestServer server;
  auto stub = server.Stub();
  testing::CreateRoom(*stub, "r", testing::SmallScenario(), 1.0);
  RoomReplicaOptions options;
  options.subscription.request =
      testing::SubscribeRequest("r", {smoke::v1::CHANNEL_METRICS}, 10.0);
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<RoomReplica> replica,
                             RoomReplica::Start(Connect(server.address()), options));
  ASSERT_NE(replica->WaitForSnapshot(0, absl::Seconds(20)), nullptr);
  absl::SleepFor(absl::Seconds(3));
  const ReplicaStats stats = replica->Stats();
  // 10 frames per simulated second at real time; the window is the last 2 s.
  EXPECT_GT(stats.stream.frames_per_s, 6.0);
  EXPECT_LT(stats.stream.frames_per_s, 14.0);
  EXPECT_GE(stats.stream.frames, 25u);
  // The stream's and the replica's counters are read one after the other while frames arrive;
  // once the network thread is joined every frame counted is in exactly one of the three.
  replica->Stop();
  const ReplicaStats settled = replica->Stats();
  EXPECT_EQ(settled.stream.frames,
            settled.snapshots + settled.undecodable + settled.awaiting_keyframe);
  const double bytes_per_frame =
      static_cast<double>(stats.stream.bytes) / static_cast<double>(stats.stream.frames);
  EXPECT_GT(bytes_per_frame, 20.0);  // room id, tick, metrics with a probe and two fires
  EXPECT_NEAR(stats.stream.kbit_per_s, bytes_per_frame * 8.0 / 1000.0 * stats.stream.frames_per_s,
              0.5 * stats.stream.kbit_per_s);
  EXPECT_FALSE(replica->Snapshot()->frame.has_grid);  // only what was asked for
  EXPECT_EQ(replica->Snapshot()->frame.metrics.probes_size(), 1);
  EXPECT_EQ(stats.stream.reconnects, 0u);
}

}  // namespace
}  // namespace smoke::client
