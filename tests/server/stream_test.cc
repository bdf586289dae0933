// Subscribe over a real loopback channel: keyframes, the codec round trip, live controls in the
// stream, deterministic playback, per-setting fan-out, slow clients, cancellation.
#include <chrono>
#include <map>
#include <thread>

#include "codec/frame_codec.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/server/test_server.h"

namespace smoke::testing {
namespace {

using smoke::v1::CHANNEL_GRID;
using smoke::v1::CHANNEL_METRICS;
using smoke::v1::CHANNEL_PARTICLES;

smoke::v1::RoomStatus Status(smoke::v1::SmokeService::Stub& stub, const std::string& id) {
  smoke::v1::GetRoomStatusRequest request;
  request.set_room_id(id);
  smoke::v1::RoomStatus status;
  EXPECT_TRUE(stub.GetRoomStatus(Context().get(), request, &status).ok());
  return status;
}

void Resume(smoke::v1::SmokeService::Stub& stub, const std::string& id) {
  smoke::v1::ResumeRoomRequest request;
  request.set_room_id(id);
  smoke::v1::RoomStatus status;
  ASSERT_TRUE(stub.ResumeRoom(Context().get(), request, &status).ok());
}

TEST(StreamTest, FramesStartWithAKeyframeAndDecode) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), 10.0);
  Subscriber sub(*stub, SubscribeRequest("r", {CHANNEL_GRID, CHANNEL_PARTICLES, CHANNEL_METRICS}));
  ASSERT_TRUE(sub.WaitForFrames(12));
  const auto frames = sub.frames();
  EXPECT_TRUE(frames[0].frame().keyframe());
  codec::FrameDecoder decoder;
  codec::DecodedFrame decoded;
  uint64_t last_tick = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const smoke::v1::Frame& frame = frames[i].frame();
    ASSERT_TRUE(decoder.Decode(frame, &decoded).ok()) << "frame " << i;
    EXPECT_EQ(frame.room_id(), "r");
    EXPECT_EQ(frame.tick() % 2, 0u) << "10 Hz at dt 0.05 s is every 2nd step";
    if (i > 0) {
      EXPECT_GT(frame.tick(), last_tick);
    }
    last_tick = frame.tick();
    EXPECT_TRUE(frame.has_grid());
    EXPECT_TRUE(frame.has_particles());
    EXPECT_EQ(frame.metrics().probes_size(), 1);
    EXPECT_GT(frames[i].tick_time_unix_us(), 0);
    EXPECT_EQ(frames[i].dropped_frames(), 0u);
  }
  EXPECT_EQ(decoded.grid.geometry.nx, 8);
  EXPECT_GT(decoded.particles.size(), 0u);
}

TEST(StreamTest, FiresAndOpeningsChangeTheStream) {
  TestServer server;
  auto stub = server.Stub();
  smoke::v1::Scenario scenario = SmallScenario();
  scenario.mutable_fires(0)->set_ignited(false);
  CreateRoom(*stub, "r", scenario, 20.0);
  Subscriber sub(*stub, SubscribeRequest("r", {CHANNEL_METRICS}, 20.0));
  ASSERT_TRUE(sub.WaitForFrames(5));
  EXPECT_EQ(sub.frames().back().frame().metrics().particles().alive(), 0);
  EXPECT_FALSE(sub.frames().back().frame().metrics().fires(0).burning());

  smoke::v1::IgniteFireRequest ignite;
  ignite.set_room_id("r");
  ignite.set_fire("f1");
  smoke::v1::RoomStatus status;
  ASSERT_TRUE(stub->IgniteFire(Context().get(), ignite, &status).ok());
  // Frames of ticks before the ignition may still be in flight to a slow reader (seen under
  // TSan: 10 frames later still none burning): wait for one the room stepped after it.
  bool stepped_after_ignition = false;
  for (int i = 0; i < 400 && !stepped_after_ignition; ++i) {
    ASSERT_TRUE(sub.WaitForFrames(sub.count() + 1));
    stepped_after_ignition = sub.frames().back().frame().tick() > status.tick();
  }
  ASSERT_TRUE(stepped_after_ignition);
  ASSERT_TRUE(sub.WaitForFrames(sub.count() + 10));
  const smoke::v1::FrameMetrics after = sub.frames().back().frame().metrics();
  EXPECT_TRUE(after.fires(0).burning());
  EXPECT_GT(after.particles().alive(), 0);
  EXPECT_EQ(after.particles().exited(), 0) << "the door is closed";

  smoke::v1::SetOpeningRequest open;
  open.set_room_id("r");
  open.set_opening("door");
  open.set_open(true);
  ASSERT_TRUE(stub->SetOpening(Context().get(), open, &status).ok());
  bool exited = false;
  for (int i = 0; i < 200 && !exited; ++i) {
    ASSERT_TRUE(sub.WaitForFrames(sub.count() + 1));
    exited = sub.frames().back().frame().metrics().particles().exited() > 0;
  }
  EXPECT_TRUE(exited) << "smoke leaves through the open door";
}

// Runs the small scenario from t = 0 with one subscriber and returns its first `n` frames.
std::vector<std::string> Playback(TestServer& server, size_t n) {
  auto stub = server.Stub();
  CreateRoom(*stub, "play", SmallScenario(), 20.0, /*paused=*/true);
  smoke::v1::SubscribeRequest request =
      SubscribeRequest("play", {CHANNEL_GRID, CHANNEL_PARTICLES, CHANNEL_METRICS}, 10.0);
  std::vector<std::string> bytes;
  {
    Subscriber sub(*stub, request);
    // The subscription is registered before the room starts.
    for (int i = 0; i < 100 && Status(*stub, "play").subscribers() == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    Resume(*stub, "play");
    EXPECT_TRUE(sub.WaitForFrames(n));
    for (const auto& response : sub.frames()) {
      if (bytes.size() < n) bytes.push_back(response.frame().SerializeAsString());
    }
  }
  smoke::v1::DeleteRoomRequest del;
  del.set_room_id("play");
  smoke::v1::DeleteRoomResponse deleted;
  EXPECT_TRUE(stub->DeleteRoom(Context().get(), del, &deleted).ok());
  return bytes;
}

TEST(StreamTest, ScenarioPlaybackIsDeterministic) {
  TestServer server;
  const std::vector<std::string> first = Playback(server, 30);
  const std::vector<std::string> second = Playback(server, 30);
  ASSERT_EQ(first.size(), 30u);
  ASSERT_EQ(second.size(), 30u);
  for (size_t i = 0; i < first.size(); ++i) EXPECT_EQ(first[i], second[i]) << "frame " << i;
  // The scenario's event at t = 1 s ran server-side: f1 emits 4000/s from then on.
  smoke::v1::Frame last;
  ASSERT_TRUE(last.ParseFromString(first.back()));
  EXPECT_GT(last.time_s(), 1.0);
  EXPECT_EQ(last.metrics().fires(0).emission_particles_per_s(), 4000.0);
}

TEST(StreamTest, SubscribersGetTheirOwnSettings) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), 10.0);
  smoke::v1::SubscribeRequest full = SubscribeRequest("r", {CHANNEL_GRID});
  smoke::v1::SubscribeRequest coarse = SubscribeRequest("r", {CHANNEL_GRID}, 10.0);
  coarse.set_lod(1);
  smoke::v1::Box* roi = coarse.mutable_region_of_interest();
  roi->mutable_min_m()->set_x(0.0);
  roi->mutable_min_m()->set_y(1.0);
  roi->mutable_min_m()->set_z(0.0);
  roi->mutable_max_m()->set_x(1.0);
  roi->mutable_max_m()->set_y(2.0);
  roi->mutable_max_m()->set_z(1.0);
  smoke::v1::SubscribeRequest particles = SubscribeRequest("r", {CHANNEL_PARTICLES}, 20.0);
  particles.set_particle_budget(100);
  particles.set_position_bits(8);
  smoke::v1::SubscribeRequest metrics = SubscribeRequest("r", {CHANNEL_METRICS}, 5.0);

  Subscriber a(*stub, full);
  Subscriber b(*stub, coarse);
  Subscriber c(*stub, particles);
  Subscriber d(*stub, metrics);
  ASSERT_TRUE(a.WaitForFrames(10));
  ASSERT_TRUE(b.WaitForFrames(10));
  ASSERT_TRUE(c.WaitForFrames(10));
  ASSERT_TRUE(d.WaitForFrames(5));
  for (const auto& r : a.frames()) {
    EXPECT_TRUE(r.frame().has_grid());
    EXPECT_FALSE(r.frame().has_particles());
    EXPECT_FALSE(r.frame().has_metrics());
    EXPECT_EQ(r.frame().grid().lod(), 0u);
    EXPECT_EQ(r.frame().grid().roi().size_x(), 8u);
  }
  for (const auto& r : b.frames()) {
    EXPECT_EQ(r.frame().grid().lod(), 1u);
    EXPECT_EQ(r.frame().grid().roi().size_x(), 2u) << "1 m of 0.5 m coded cells";
    EXPECT_EQ(r.frame().grid().roi().origin_y(), 2u);
  }
  for (const auto& r : c.frames()) {
    EXPECT_FALSE(r.frame().has_grid());
    EXPECT_LE(r.frame().particles().count(), 100u);
    EXPECT_EQ(r.frame().particles().position_bits(), 8u);
  }
  for (const auto& r : d.frames()) {
    EXPECT_FALSE(r.frame().has_grid());
    EXPECT_TRUE(r.frame().has_metrics());
    EXPECT_EQ(r.frame().tick() % 4, 0u) << "5 Hz at dt 0.05 s";
  }
}

TEST(StreamTest, ParticleErrorBoundAndHeatBitsReachTheEncoder) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), 10.0);
  smoke::v1::SubscribeRequest bounded = SubscribeRequest("r", {CHANNEL_PARTICLES}, 10.0);
  bounded.set_max_position_error_m(0.01);
  bounded.set_heat_bits(5);
  bounded.set_position_bits(16);  // ignored: the error bound decides
  Subscriber s(*stub, bounded);
  ASSERT_TRUE(s.WaitForFrames(5));
  for (const auto& r : s.frames()) {
    const smoke::v1::EncodedParticles& p = r.frame().particles();
    EXPECT_EQ(p.heat_bits(), 5u);
    EXPECT_LE(p.max_position_error_m(), 0.01);
    // 2 m at <= 1 cm per axis: 100 steps, far fewer than 16 bits' 65535.
    EXPECT_EQ(p.steps_x(), 100u);
    EXPECT_EQ(p.steps_y(), 100u);
  }
}

TEST(StreamTest, SameSettingSharesOneEncodingAndTheSameBytes) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), 10.0, /*paused=*/true);
  const smoke::v1::SubscribeRequest request =
      SubscribeRequest("r", {CHANNEL_GRID, CHANNEL_PARTICLES}, 10.0);
  std::vector<std::unique_ptr<Subscriber>> subs;
  for (int i = 0; i < 5; ++i) subs.push_back(std::make_unique<Subscriber>(*stub, request));
  for (int i = 0; i < 200 && Status(*stub, "r").subscribers() < 5; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  Resume(*stub, "r");
  for (auto& s : subs) ASSERT_TRUE(s->WaitForFrames(10));
  std::map<uint64_t, std::string> by_tick;
  for (const auto& r : subs[0]->frames()) by_tick[r.frame().tick()] = r.frame().SerializeAsString();
  for (size_t i = 1; i < subs.size(); ++i) {
    for (const auto& r : subs[i]->frames()) {
      auto it = by_tick.find(r.frame().tick());
      if (it != by_tick.end()) {
        EXPECT_EQ(it->second, r.frame().SerializeAsString());
      }
    }
  }
}

// On a fake clock, so that the room's pace is the test's and not the machine's: a client that
// stops reading neither holds the room back nor costs the readers a frame; its queue drops.
TEST(StreamTest, StalledSubscriberDropsFramesWhileOthersKeepFullRate) {
  FakeClock clock;
  TestServerOptions options;
  options.queue_frames = 4;
  options.clock = &clock;
  TestServer server(options);
  auto stub = server.Stub();
  smoke::v1::Scenario scenario = SmallScenario();
  scenario.mutable_fires(0)->set_emission_particles_per_s(10000);
  scenario.mutable_settings()->set_particle_budget(20000);
  CreateRoom(*stub, "r", scenario, 5.0);
  smoke::v1::SubscribeRequest heavy =
      SubscribeRequest("r", {CHANNEL_GRID, CHANNEL_PARTICLES, CHANNEL_METRICS}, 20.0);
  heavy.set_particle_budget(20000);
  heavy.set_position_bits(16);
  auto other_client = server.SeparateStub(/*small_window=*/true);
  Subscriber stalled(*other_client, heavy, kObserverToken, /*stalled=*/true);
  Subscriber reader(*stub, heavy);
  Subscriber light(*stub, SubscribeRequest("r", {CHANNEL_METRICS}, 20.0));
  // 12 simulated seconds at 5x: 240 steps of 10 ms, a frame each at 20 Hz. The readers get
  // each frame before the next step; the stalled client reads nothing meanwhile.
  const auto readers_keep_up = [&](uint64_t tick) {
    ASSERT_TRUE(reader.WaitForTick(tick)) << "tick " << tick;
    ASSERT_TRUE(light.WaitForTick(tick)) << "tick " << tick;
  };
  const smoke::v1::RoomStatus status =
      AdvanceRoomSteps(clock, *stub, "r", 240, absl::Milliseconds(10), readers_keep_up);
  EXPECT_EQ(status.tick(), 240u) << "the stalled client does not slow the room";
  EXPECT_GE(light.count(), 240u);
  EXPECT_GE(reader.count(), 240u);
  EXPECT_EQ(reader.frames().back().dropped_frames(), 0u);
  EXPECT_EQ(light.frames().back().dropped_frames(), 0u);

  // Released, the stalled client reads what its transport held, then the latest frames, and
  // learns how many it missed; every frame it got still decodes.
  const size_t before = stalled.count();
  EXPECT_LT(before, 5u);
  stalled.Release();
  for (int i = 0; i < 200 && !stalled.WaitForFrames(before + 20, absl::Milliseconds(1)); ++i) {
    AdvanceRoomSteps(clock, *stub, "r", 1, absl::Milliseconds(10));
  }
  ASSERT_TRUE(stalled.WaitForFrames(before + 20));
  const auto frames = stalled.frames();
  EXPECT_GT(frames.back().dropped_frames(), 0u);
  codec::FrameDecoder decoder;
  codec::DecodedFrame decoded;
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_TRUE(decoder.Decode(frames[i].frame(), &decoded).ok()) << "frame " << i;
  }
}

// The GPU backend (llvmpipe where there is no GPU): created on one thread, stepped on the
// scheduler's, read back for status on gRPC's, all through the adapter's GPU thread.
TEST(StreamTest, GpuRoomStepsAndStreams) {
  TestServer server;
  auto stub = server.Stub();
  smoke::v1::Scenario scenario = SmallScenario();
  scenario.mutable_settings()->set_backend(smoke::v1::BACKEND_GPU);
  smoke::v1::CreateRoomRequest request;
  request.set_room_id("gpu");
  *request.mutable_scenario() = scenario;
  request.set_time_scale(5.0);
  smoke::v1::RoomInfo info;
  const grpc::Status created = stub->CreateRoom(Context().get(), request, &info);
  if (created.error_code() == grpc::StatusCode::UNAVAILABLE) {
    GTEST_SKIP() << "no GPU backend here: " << created.error_message();
  }
  ASSERT_TRUE(created.ok()) << created.error_message();
  EXPECT_EQ(info.backend(), "gpu");
  Subscriber sub(*stub, SubscribeRequest("gpu", {CHANNEL_GRID, CHANNEL_PARTICLES, CHANNEL_METRICS}));
  ASSERT_TRUE(sub.WaitForFrames(5));
  const smoke::v1::RoomStatus status = Status(*stub, "gpu");
  EXPECT_GT(status.particles().alive(), 0);
  EXPECT_FALSE(status.paused()) << "no GPU error paused the room";
  codec::FrameDecoder decoder;
  codec::DecodedFrame decoded;
  for (const auto& r : sub.frames()) EXPECT_TRUE(decoder.Decode(r.frame(), &decoded).ok());
}

TEST(StreamTest, CancelledSubscriberIsRemoved) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), 10.0);
  Subscriber sub(*stub, SubscribeRequest("r", {CHANNEL_METRICS}, 20.0));
  ASSERT_TRUE(sub.WaitForFrames(3));
  EXPECT_EQ(Status(*stub, "r").subscribers(), 1u);
  sub.Cancel();
  EXPECT_EQ(sub.Finish().error_code(), grpc::StatusCode::CANCELLED);
  uint32_t left = 1;
  for (int i = 0; i < 200 && left != 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    left = Status(*stub, "r").subscribers();
  }
  EXPECT_EQ(left, 0u);
  EXPECT_GE(Status(*stub, "r").frames_sent(), 3u);
}

TEST(StreamTest, DeletingTheRoomEndsItsStreams) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), 10.0);
  Subscriber sub(*stub, SubscribeRequest("r", {CHANNEL_GRID}, 20.0));
  ASSERT_TRUE(sub.WaitForFrames(2));
  smoke::v1::DeleteRoomRequest del;
  del.set_room_id("r");
  smoke::v1::DeleteRoomResponse deleted;
  ASSERT_TRUE(stub->DeleteRoom(Context().get(), del, &deleted).ok());
  const grpc::Status end = sub.Finish();
  EXPECT_EQ(end.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_THAT(end.error_message(), ::testing::HasSubstr("deleted"));
}

TEST(StreamTest, StreamDeadlineIsHonoured) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), 1.0);
  grpc::ClientContext context;
  context.AddMetadata("authorization", std::string("Bearer ") + kObserverToken);
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(300));
  auto reader = stub->Subscribe(&context, SubscribeRequest("r", {CHANNEL_METRICS}, 20.0));
  smoke::v1::SubscribeResponse response;
  while (reader->Read(&response)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
}

// SmallScenario on a 1/16 m grid: 32^3 cells, so that the grid alone costs about 1 Mbit/s at
// full resolution and the bandwidth budget has something to decide.
smoke::v1::Scenario FineScenario() {
  smoke::v1::Scenario s = SmallScenario();
  s.mutable_room()->set_cell_size_m(0.0625);
  return s;
}

smoke::v1::SubscribeRequest BudgetRequest(const std::string& room, uint32_t kbit_s) {
  smoke::v1::SubscribeRequest r =
      SubscribeRequest(room, {CHANNEL_GRID, CHANNEL_PARTICLES, CHANNEL_METRICS}, 10.0);
  r.set_max_kbit_per_s(kbit_s);
  return r;
}

TEST(StreamTest, BudgetPicksTheLevelAndTheFrameSaysWhich) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", FineScenario(), 10.0);
  Subscriber low(*stub, BudgetRequest("r", 250));
  Subscriber high(*stub, BudgetRequest("r", 4000));
  Subscriber unset(*stub, BudgetRequest("r", 0));
  ASSERT_TRUE(low.WaitForFrames(3));
  ASSERT_TRUE(high.WaitForFrames(3));
  ASSERT_TRUE(unset.WaitForFrames(3));
  const smoke::v1::Frame first_low = low.frames()[0].frame();
  const smoke::v1::Frame first_high = high.frames()[0].frame();
  ASSERT_TRUE(first_low.has_stream());
  EXPECT_EQ(first_low.stream().budget_kbit_per_s(), 250u);
  EXPECT_EQ(first_high.stream().budget_kbit_per_s(), 4000u);
  EXPECT_EQ(unset.frames()[0].frame().stream().budget_kbit_per_s(), 1000u) << "the default";
  EXPECT_LT(first_low.stream().level(), first_high.stream().level());
  EXPECT_EQ(first_high.stream().levels(), first_low.stream().levels());
  // The level is what the frame carries.
  EXPECT_EQ(first_low.grid().lod(), first_low.stream().lod());
  EXPECT_GT(first_low.grid().lod(), first_high.grid().lod());
  codec::FrameDecoder decoder;
  codec::DecodedFrame decoded;
  for (const auto& r : low.frames()) {
    ASSERT_TRUE(decoder.Decode(r.frame(), &decoded).ok());
    EXPECT_EQ(decoded.stream.level(), r.frame().stream().level());
  }
  // A metrics-only stream has nothing to fit.
  Subscriber metrics(*stub, SubscribeRequest("r", {CHANNEL_METRICS}, 10.0));
  ASSERT_TRUE(metrics.WaitForFrames(1));
  EXPECT_FALSE(metrics.frames()[0].frame().has_stream());
}

TEST(StreamTest, NearbyBudgetsShareOneEncoder) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", FineScenario(), 10.0, /*paused=*/true);
  smoke::v1::SubscribeRequest a = BudgetRequest("r", 900);
  smoke::v1::SubscribeRequest b = BudgetRequest("r", 999);
  b.set_particle_budget(9999);  // 9999 and 8500 both snap down to 8000
  a.set_particle_budget(8500);
  Subscriber sa(*stub, a);
  Subscriber sb(*stub, b);
  for (int i = 0; i < 200 && Status(*stub, "r").subscribers() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  Resume(*stub, "r");
  ASSERT_TRUE(sa.WaitForFrames(5));
  ASSERT_TRUE(sb.WaitForFrames(5));
  std::map<uint64_t, std::string> by_tick;
  for (const auto& r : sa.frames()) by_tick[r.frame().tick()] = r.frame().SerializeAsString();
  int same = 0;
  for (const auto& r : sb.frames()) {
    EXPECT_EQ(r.frame().stream().budget_kbit_per_s(), 500u);
    auto it = by_tick.find(r.frame().tick());
    if (it == by_tick.end()) continue;
    EXPECT_EQ(it->second, r.frame().SerializeAsString()) << "one encoder, the same bytes";
    ++same;
  }
  EXPECT_GT(same, 0);
}

TEST(StreamTest, DistinctStreamCapsAnswerResourceExhausted) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), 10.0, /*paused=*/true);
  // Eight distinct settings (one per budget class, and a coarser grid) fill the observer
  // token's cap of distinct encoders in the room.
  std::vector<std::unique_ptr<Subscriber>> subs;
  for (uint32_t kbit_s : {250u, 500u, 1000u, 2000u, 4000u, 8000u, 16000u}) {
    subs.push_back(std::make_unique<Subscriber>(*stub, BudgetRequest("r", kbit_s)));
  }
  smoke::v1::SubscribeRequest coarse = BudgetRequest("r", 1000);
  coarse.set_lod(1);
  subs.push_back(std::make_unique<Subscriber>(*stub, coarse));
  for (int i = 0; i < 500 && Status(*stub, "r").subscribers() < 8; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(Status(*stub, "r").subscribers(), 8u);
  smoke::v1::SubscribeRequest ninth = BudgetRequest("r", 1000);
  ninth.set_lod(2);
  Subscriber over(*stub, ninth);
  const grpc::Status status = over.Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(status.error_message(), ::testing::HasSubstr("distinct stream settings"));
  EXPECT_THAT(status.error_message(), ::testing::HasSubstr("token"));
  // A setting already streamed still joins, and so does another token's new one.
  Subscriber shared(*stub, BudgetRequest("r", 1500));  // snaps to 1000
  Subscriber other(*stub, ninth, kInstructorToken);
  for (int i = 0; i < 500 && Status(*stub, "r").subscribers() < 10; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(Status(*stub, "r").subscribers(), 10u);
}

TEST(StreamTest, SootAndTemperatureFieldsDecodeWithTheirBounds) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), 10.0);
  smoke::v1::SubscribeRequest request =
      SubscribeRequest("r", {smoke::v1::CHANNEL_SOOT, smoke::v1::CHANNEL_TEMPERATURE}, 10.0);
  request.set_lod(1);
  Subscriber sub(*stub, request);
  ASSERT_TRUE(sub.WaitForFrames(3));
  codec::FrameDecoder decoder;
  codec::DecodedFrame decoded;
  for (const auto& r : sub.frames()) {
    const smoke::v1::Frame& frame = r.frame();
    EXPECT_FALSE(frame.has_grid());
    EXPECT_FALSE(frame.has_particles());
    ASSERT_TRUE(frame.has_soot_kg_m3());
    ASSERT_TRUE(frame.has_temperature_c());
    EXPECT_EQ(frame.soot_kg_m3().lod(), frame.stream().lod());
    ASSERT_TRUE(decoder.Decode(frame, &decoded).ok());
    // The 2 m room at 0.25 m: 8 cells per axis, 4 at lod 1.
    EXPECT_EQ(decoded.soot_kg_m3.size, (std::array<int, 3>{4, 4, 4}));
    EXPECT_EQ(decoded.temperature_c.values.size(), 64u);
    EXPECT_EQ(decoded.soot_kg_m3.min, 0.0);
    EXPECT_EQ(decoded.soot_kg_m3.max, codec::kSootMaxKgM3);
    EXPECT_EQ(decoded.temperature_c.min, codec::kTemperatureMinC);
    for (float t : decoded.temperature_c.values) {
      EXPECT_GE(t, 20.0f - 0.02f) << "nothing is colder than the ambient air";
    }
    for (float soot : decoded.soot_kg_m3.values) EXPECT_GE(soot, 0.0f);
  }
}

}  // namespace
}  // namespace smoke::testing
