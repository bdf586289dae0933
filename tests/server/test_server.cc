#include "tests/server/test_server.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "gtest/gtest.h"
#include "server/service/service_log.h"

namespace smoke::testing {

TempDir::TempDir() {
  std::string tmpl = (std::filesystem::temp_directory_path() / "smoke-server-test-XXXXXX").string();
  char* made = ::mkdtemp(tmpl.data());
  path_ = made != nullptr ? std::string(made) : std::string();
}

TempDir::~TempDir() {
  std::error_code ignored;
  if (!path_.empty()) std::filesystem::remove_all(path_, ignored);
}

std::string TempDir::Write(const std::string& name, const std::string& text) const {
  const std::string path = (std::filesystem::path(path_) / name).string();
  std::ofstream(path) << text;
  // Owner only, as a token file must be (TokenStore::LoadFile refuses one others can read).
  std::filesystem::permissions(path, std::filesystem::perms::owner_read |
                                         std::filesystem::perms::owner_write);
  return path;
}

void AddSpanSpace(smoke::v1::Room* room, const std::string& name, double x0, double x1) {
  smoke::v1::Space* space = room->add_spaces();
  space->set_name(name);
  space->mutable_box_m()->mutable_min_m()->set_x(x0);
  space->mutable_box_m()->mutable_max_m()->set_x(x1);
  space->mutable_box_m()->mutable_max_m()->set_y(room->size_m().y());
  space->mutable_box_m()->mutable_max_m()->set_z(room->size_m().z());
}

smoke::v1::Scenario SmallScenario() {
  smoke::v1::Scenario s;
  s.set_name("small");
  smoke::v1::Room* room = s.mutable_room();
  room->set_name("room");
  room->mutable_size_m()->set_x(2.0);
  room->mutable_size_m()->set_y(2.0);
  room->mutable_size_m()->set_z(2.0);
  room->set_cell_size_m(0.25);
  smoke::v1::Opening* door = room->add_openings();
  door->set_name("door");
  door->set_kind(smoke::v1::OPENING_KIND_DOOR);
  door->set_wall(smoke::v1::WALL_X_MAX);
  door->set_u_min_m(0.5);
  door->set_u_max_m(1.5);
  door->set_v_min_m(0.0);
  door->set_v_max_m(2.0);
  door->set_open(false);
  smoke::v1::SimSettings* settings = s.mutable_settings();
  settings->set_backend(smoke::v1::BACKEND_CPU);
  settings->set_seed(7);
  // 20 steps per simulated second (the default is 10): the tests count ticks at this rate
  // (10 Hz frames are every 2nd step, 5 Hz every 4th).
  settings->set_dt_s(0.05);
  settings->set_particle_budget(50000);
  smoke::v1::Fire* f1 = s.add_fires();
  f1->set_name("f1");
  f1->mutable_position_m()->set_x(1.0);
  f1->mutable_position_m()->set_z(1.0);
  f1->set_area_m2(0.25);
  f1->set_emission_particles_per_s(2000);
  f1->set_ignited(true);
  smoke::v1::Fire* f2 = s.add_fires();
  f2->set_name("f2");
  f2->mutable_position_m()->set_x(0.5);
  f2->mutable_position_m()->set_z(0.5);
  f2->set_area_m2(0.0625);
  f2->set_emission_particles_per_s(1000);
  f2->set_ignited(false);
  smoke::v1::Event* event = s.add_events();
  event->set_time_s(1.0);
  event->mutable_change_fire()->set_fire("f1");
  event->mutable_change_fire()->set_emission_particles_per_s(4000);
  smoke::v1::Probe* probe = s.add_probes();
  probe->set_name("p1");
  probe->mutable_position_m()->set_x(1.0);
  probe->mutable_position_m()->set_y(1.8);
  probe->mutable_position_m()->set_z(1.0);
  return s;
}

TestServer::TestServer(const TestServerOptions& options) {
  service::SmokeServerOptions server_options;
  server_options.listen_address = "127.0.0.1:0";
  server_options.insecure = true;
  server_options.metrics_port = 0;
  if (options.tokens) {
    server_options.token_file = dir_.Write(
        "tokens", absl::StrCat("# test tokens\n", kInstructorToken, " instructor alice\n",
                               kObserverToken, " observer bob\n"));
  }
  server_options.sim.default_backend = smoke::v1::BACKEND_CPU;
  server_options.limits.subscriber_queue_frames = options.queue_frames;
  server_options.limits.max_rooms = options.max_rooms;
  server_options.limits.max_particles_per_room = 200000;
  server_options.limits.max_time_scale = 50.0;
  server_options.shutdown_grace = absl::Seconds(1);
  server_options.clock = options.clock;
  Start(server_options);
}

TestServer::TestServer(const service::SmokeServerOptions& options) { Start(options); }

void TestServer::Start(const service::SmokeServerOptions& options) {
  service::SetLogQuiet(std::getenv("SMOKE_TEST_LOG") == nullptr);
  absl::StatusOr<std::unique_ptr<service::SmokeServer>> server =
      service::SmokeServer::Start(options);
  if (!server.ok()) {
    ADD_FAILURE() << server.status();
    return;
  }
  server_ = *std::move(server);
  address_ = server_->address();
  if (options.insecure) {
    channel_ = grpc::CreateChannel(address_, grpc::InsecureChannelCredentials());
  }
}

TestServer::~TestServer() { Shutdown(); }

void TestServer::Shutdown() {
  if (server_ != nullptr) server_->Shutdown();
}

std::unique_ptr<smoke::v1::SmokeService::Stub> TestServer::Stub() const {
  return smoke::v1::SmokeService::NewStub(channel_);
}

std::unique_ptr<smoke::v1::SmokeService::Stub> TestServer::SeparateStub(bool small_window) const {
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  if (small_window) {
    args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
    args.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 65536);
  }
  return smoke::v1::SmokeService::NewStub(
      grpc::CreateCustomChannel(address_, grpc::InsecureChannelCredentials(), args));
}

std::unique_ptr<grpc::ClientContext> Context(const std::string& token) {
  auto context = std::make_unique<grpc::ClientContext>();
  if (!token.empty()) context->AddMetadata("authorization", absl::StrCat("Bearer ", token));
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  return context;
}

smoke::v1::RoomInfo CreateRoom(smoke::v1::SmokeService::Stub& stub, const std::string& id,
                               const smoke::v1::Scenario& scenario, double time_scale,
                               bool paused) {
  smoke::v1::CreateRoomRequest request;
  request.set_room_id(id);
  *request.mutable_scenario() = scenario;
  request.set_time_scale(time_scale);
  request.set_start_paused(paused);
  smoke::v1::RoomInfo info;
  const grpc::Status status = stub.CreateRoom(Context().get(), request, &info);
  EXPECT_TRUE(status.ok()) << status.error_code() << " " << status.error_message();
  return info;
}

smoke::v1::RoomStatus RoomStatusOf(smoke::v1::SmokeService::Stub& stub, const std::string& id) {
  smoke::v1::GetRoomStatusRequest request;
  request.set_room_id(id);
  smoke::v1::RoomStatus status;
  const grpc::Status rpc = stub.GetRoomStatus(Context().get(), request, &status);
  EXPECT_TRUE(rpc.ok()) << rpc.error_code() << " " << rpc.error_message();
  return status;
}

namespace {

// Polls the room's status until its tick reaches `tick`; false after 20 s of real time.
bool AwaitTick(smoke::v1::SmokeService::Stub& stub, const std::string& id, uint64_t tick,
               smoke::v1::RoomStatus* status) {
  const absl::Time give_up = absl::Now() + absl::Seconds(20);
  while (true) {
    *status = RoomStatusOf(stub, id);
    if (status->tick() >= tick) return true;
    if (absl::Now() > give_up) return false;
    absl::SleepFor(absl::Microseconds(200));
  }
}

}  // namespace

smoke::v1::RoomStatus AdvanceRoomSteps(FakeClock& clock, smoke::v1::SmokeService::Stub& stub,
                                       const std::string& id, int steps, absl::Duration step_wall,
                                       const std::function<void(uint64_t tick)>& after_each) {
  smoke::v1::RoomStatus status = RoomStatusOf(stub, id);
  clock.Advance(absl::Microseconds(1));
  for (int i = 0; i < steps; ++i) {
    const uint64_t tick = status.tick() + 1;
    clock.Advance(step_wall);
    if (!AwaitTick(stub, id, tick, &status)) {
      ADD_FAILURE() << "room " << id << " did not reach tick " << tick << " (at " << status.tick()
                    << ")";
      return status;
    }
    if (after_each) after_each(tick);
  }
  return status;
}

smoke::v1::SubscribeRequest SubscribeRequest(const std::string& room_id,
                                             std::vector<smoke::v1::Channel> channels,
                                             double rate_hz) {
  smoke::v1::SubscribeRequest request;
  request.set_room_id(room_id);
  for (smoke::v1::Channel c : channels) request.add_channels(c);
  request.set_rate_hz(rate_hz);
  return request;
}

Subscriber::Subscriber(smoke::v1::SmokeService::Stub& stub,
                       const smoke::v1::SubscribeRequest& request, const std::string& token,
                       bool stalled) {
  if (!token.empty()) context_.AddMetadata("authorization", absl::StrCat("Bearer ", token));
  reader_ = stub.Subscribe(&context_, request);
  thread_ = std::thread([this, stalled] {
    if (stalled) {
      // Never read: the server's writes back up, this stream's queue fills.
      while (!release_.load()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    smoke::v1::SubscribeResponse response;
    while (reader_->Read(&response)) {
      absl::MutexLock lock(&mu_);
      frames_.push_back(response);
    }
    grpc::Status status = reader_->Finish();
    absl::MutexLock lock(&mu_);
    status_ = status;
    done_ = true;
  });
}

Subscriber::~Subscriber() {
  context_.TryCancel();
  release_.store(true);
  if (thread_.joinable()) thread_.join();
}

bool Subscriber::WaitForFrames(size_t n, absl::Duration timeout) {
  absl::MutexLock lock(&mu_);
  auto ready = [this, n]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return done_ || frames_.size() >= n;
  };
  mu_.AwaitWithTimeout(absl::Condition(&ready), timeout);
  return frames_.size() >= n;
}

bool Subscriber::WaitForTick(uint64_t tick, absl::Duration timeout) {
  absl::MutexLock lock(&mu_);
  auto reached = [this, tick]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return done_ || (!frames_.empty() && frames_.back().frame().tick() >= tick);
  };
  mu_.AwaitWithTimeout(absl::Condition(&reached), timeout);
  return !frames_.empty() && frames_.back().frame().tick() >= tick;
}

grpc::Status Subscriber::Finish(absl::Duration timeout) {
  release_.store(true);
  absl::MutexLock lock(&mu_);
  if (!mu_.AwaitWithTimeout(absl::Condition(&done_), timeout)) {
    return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "test: stream did not end");
  }
  return status_;
}

std::vector<smoke::v1::SubscribeResponse> Subscriber::frames() const {
  absl::MutexLock lock(&mu_);
  return frames_;
}

size_t Subscriber::count() const {
  absl::MutexLock lock(&mu_);
  return frames_.size();
}

}  // namespace smoke::testing
