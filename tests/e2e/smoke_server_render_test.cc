// End to end: the real smoke-server binary, the closed-room scenario played back on the server
// at a fast time scale, two subscribers with different settings (full grid + metrics; lod 1
// grid + a 5000-particle budget) decoded with codec::FrameDecoder over gRPC, and a frame
// rendered with SceneRenderer: the top of the room must look smoky and the air near the floor
// clear. SMOKE_E2E_OUT=dir keeps the PNGs.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "client/connection.h"
#include "client/render/scene_renderer.h"
#include "client/render/view_transform.h"
#include "codec/frame_codec.h"
#include "google/protobuf/text_format.h"
#include "gtest/gtest.h"
#include "smoke/v1/service.grpc.pb.h"
#include "tests/render/render_test_util.h"
#include "tests/support/status_matchers.h"

extern char** environ;

namespace smoke {
namespace {

using render::testing::MeanOf;
using render::testing::Region;
using render::testing::RegionOf;
using render::testing::Rgb;

// smoke-server as a child process on a free loopback port; SIGTERM on destruction.
class ServerProcess {
 public:
  ~ServerProcess() { (void)Stop(); }

  // Starts the binary and waits (up to 30 s) for its "listening on" line.
  absl::Status Start(const std::string& binary, const std::string& log_path) {
    int out[2];
    if (pipe(out) != 0) return absl::InternalError("pipe failed");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log_path.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<std::string> args = {binary, "--insecure", "--listen", "127.0.0.1:0",
                                     "--metrics_port", "-1", "--max_time_scale", "100"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, binary.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(out[1]);
    if (rc != 0) {
      close(out[0]);
      return absl::InternalError(absl::StrCat("posix_spawn ", binary, " failed: ", rc));
    }
    // Read stdout until the listening line (the pipe stays open; the server prints little).
    std::string text;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    fcntl(out[0], F_SETFL, O_NONBLOCK);
    const std::string marker = "listening on 127.0.0.1:";
    while (std::chrono::steady_clock::now() < deadline) {
      char buf[256];
      const ssize_t n = read(out[0], buf, sizeof(buf));
      if (n > 0) text.append(buf, static_cast<size_t>(n));
      const size_t at = text.find(marker);
      if (at != std::string::npos) {
        const size_t end = text.find_first_not_of("0123456789", at + marker.size());
        if (end != std::string::npos &&
            absl::SimpleAtoi(text.substr(at + marker.size(), end - at - marker.size()), &port_)) {
          // Keep draining stdout so that the server never blocks on a full pipe.
          const int fd = out[0];
          fcntl(fd, F_SETFL, 0);
          drain_ = std::thread([fd] {
            char sink[256];
            while (read(fd, sink, sizeof(sink)) > 0) {
            }
            close(fd);
          });
          return absl::OkStatus();
        }
      }
      if (n == 0) break;  // the server exited
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    close(out[0]);
    return absl::UnavailableError(absl::StrCat("smoke-server printed no listening line: ", text));
  }

  // SIGTERM, then the exit status (-1 when it did not exit normally).
  int Stop() {
    if (pid_ <= 0) return -1;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    if (drain_.joinable()) drain_.join();  // ends at EOF, once the server has exited
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  int port() const { return port_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::thread drain_;
};

// One Subscribe stream read on its own thread until a frame at or after `until_s` of simulated
// time (or the wall-clock deadline), decoding every frame.
struct Subscription {
  smoke::v1::SubscribeRequest request;
  codec::FrameDecoder decoder;
  codec::DecodedFrame last;  // the last frame that decoded
  int frames = 0;
  int keyframes = 0;
  int decode_errors = 0;
  std::string error;
  grpc::Status status;

  void Run(const client::Connection& connection, double until_s,
           std::chrono::system_clock::time_point deadline) {
    auto stub = connection.Stub();
    std::unique_ptr<grpc::ClientContext> context = connection.NewContext();
    context->set_deadline(deadline);
    std::unique_ptr<grpc::ClientReader<smoke::v1::SubscribeResponse>> reader =
        stub->Subscribe(context.get(), request);
    smoke::v1::SubscribeResponse response;
    codec::DecodedFrame frame;
    while (reader->Read(&response)) {
      ++frames;
      if (response.frame().keyframe()) ++keyframes;
      if (absl::Status s = decoder.Decode(response.frame(), &frame); !s.ok()) {
        ++decode_errors;
        error = std::string(s.message());
        continue;
      }
      last = frame;
      if (frame.time_s >= until_s) {
        context->TryCancel();
        break;
      }
    }
    status = reader->Finish();
  }
};

std::string OutPath(const std::string& name) {
  const char* dir = std::getenv("SMOKE_E2E_OUT");
  if (dir != nullptr && *dir != '\0') return std::string(dir) + "/" + name;
  return (std::filesystem::temp_directory_path() / absl::StrCat("smoke_e2e_", getpid(), "_", name))
      .string();
}

TEST(EndToEndTest, ServerPlaybackStreamsTwoSettingsAndTheRenderShowsTheSmokeLayer) {
  // The renderer first: without EGL there is nothing to check on the pixels.
  render::RenderSettings settings;
  settings.width = 480;
  settings.height = 270;
  absl::StatusOr<std::unique_ptr<render::SceneRenderer>> renderer =
      render::SceneRenderer::Create(settings);
  if (!renderer.ok() && renderer.status().code() == absl::StatusCode::kUnavailable &&
      render::testing::EglSwitchedOff()) {
    GTEST_SKIP() << "EGL switched off: " << renderer.status();
  }
  ASSERT_TRUE(renderer.ok()) << renderer.status();

  std::ifstream file(SMOKE_SCENARIO_FILE);
  ASSERT_TRUE(file) << SMOKE_SCENARIO_FILE;
  std::stringstream text;
  text << file.rdbuf();
  smoke::v1::CreateRoomRequest create;
  create.set_room_id("e2e-closed-room");
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(text.str(), create.mutable_scenario()));
  create.set_time_scale(8.0);  // as fast as the machine steps it; the layer forms in ~10 s
  create.set_start_paused(true);  // both subscribers see the room from t = 0

  const std::string log = OutPath("server.log");
  ServerProcess server;
  ASSERT_TRUE(server.Start(SMOKE_SERVER_BINARY, log).ok());
  client::ConnectionOptions options;
  options.address = absl::StrCat("127.0.0.1:", server.port());
  options.insecure = true;
  absl::StatusOr<client::Connection> connection = client::Connection::Open(options);
  ASSERT_TRUE(connection.ok()) << connection.status();
  auto stub = connection->Stub();

  smoke::v1::RoomInfo info;
  {
    auto context = connection->NewContext(absl::Seconds(30));
    const grpc::Status st = stub->CreateRoom(context.get(), create, &info);
    ASSERT_TRUE(st.ok()) << st.error_message();
  }
  const std::array<float, 3> room = {static_cast<float>(info.nx() * info.cell_size_m()),
                                     static_cast<float>(info.ny() * info.cell_size_m()),
                                     static_cast<float>(info.nz() * info.cell_size_m())};
  EXPECT_FLOAT_EQ(room[0], 4.0f);
  EXPECT_FLOAT_EQ(room[1], 3.0f);

  Subscription full;
  full.request.set_room_id(info.room_id());
  full.request.add_channels(smoke::v1::CHANNEL_GRID);
  full.request.add_channels(smoke::v1::CHANNEL_METRICS);
  full.request.set_rate_hz(2.0);
  Subscription coarse;
  coarse.request.set_room_id(info.room_id());
  coarse.request.add_channels(smoke::v1::CHANNEL_GRID);
  coarse.request.add_channels(smoke::v1::CHANNEL_PARTICLES);
  coarse.request.set_rate_hz(2.0);
  coarse.request.set_lod(1);
  coarse.request.set_particle_budget(5000);

  constexpr double kUntilS = 20.0;
  const auto deadline = std::chrono::system_clock::now() + std::chrono::seconds(150);
  std::thread a([&] { full.Run(*connection, kUntilS, deadline); });
  std::thread b([&] { coarse.Run(*connection, kUntilS, deadline); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // both streams open
  {
    smoke::v1::ResumeRoomRequest resume;
    resume.set_room_id(info.room_id());
    smoke::v1::RoomStatus status;
    auto context = connection->NewContext(absl::Seconds(30));
    const grpc::Status st = stub->ResumeRoom(context.get(), resume, &status);
    EXPECT_TRUE(st.ok()) << st.error_message();
  }
  a.join();
  b.join();

  for (const Subscription* sub : {&full, &coarse}) {
    EXPECT_EQ(sub->decode_errors, 0) << sub->error;
    EXPECT_GE(sub->frames, 10);
    EXPECT_GE(sub->keyframes, 1);
    EXPECT_GE(sub->last.time_s, kUntilS)
        << "the stream ended early: " << sub->status.error_message();
    ASSERT_TRUE(sub->last.has_grid);
  }
  // Each subscriber got its own setting.
  const codec::GridGeometry& g0 = full.last.grid.geometry;
  const codec::GridGeometry& g1 = coarse.last.grid.geometry;
  EXPECT_EQ(g0.lod, 0);
  EXPECT_EQ(g0.size, (std::array<int, 3>{32, 24, 32}));
  EXPECT_EQ(g1.lod, 1);
  EXPECT_EQ(g1.size, (std::array<int, 3>{16, 12, 16}));
  EXPECT_FALSE(full.last.has_particles);
  ASSERT_TRUE(coarse.last.has_particles);
  EXPECT_GT(coarse.last.particles.size(), 1000u);
  EXPECT_LE(coarse.last.particles.size(), 5000u);
  EXPECT_GT(full.last.metrics.layer_height_m(), 0.0);
  EXPECT_LT(full.last.metrics.layer_height_m(), 2.8);  // a layer has formed under the ceiling

  // Looking at the back wall (z = 4) through the open front wall, level with the middle of the
  // room. Bands on the side wall x = 0 near the back, whose rays stay 1.5 m or more from the
  // plume's axis (x = z = 2 m): one under the ceiling, one above the floor.
  const render::Camera camera{{2.0f, 1.5f, -3.5f}, {2.0f, 1.5f, 2.0f}, 50.0f};
  SMOKE_ASSERT_OK_AND_ASSIGN(render::ViewTransform view,
                             render::ViewTransform::Create(camera, settings.width,
                                                           settings.height, room));
  const Region top = RegionOf(view, {{0.0f, 2.5f, 1.0f}, {0.0f, 2.9f, 3.9f}});
  const Region floor = RegionOf(view, {{0.0f, 0.1f, 1.0f}, {0.0f, 0.5f, 3.9f}});
  ASSERT_GT(top.pixels(), 50);
  ASSERT_GT(floor.pixels(), 50);

  absl::StatusOr<render::Image> empty = (*renderer)->Render({room, nullptr, nullptr}, camera);
  ASSERT_TRUE(empty.ok()) << empty.status();
  for (const Subscription* sub : {&full, &coarse}) {
    const render::SceneInput scene{room, &sub->last.grid,
                                   sub->last.has_particles ? &sub->last.particles : nullptr};
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<render::Image> image = (*renderer)->Render(scene, camera);
    const double render_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(image.ok()) << image.status();
    const std::string png = OutPath(absl::StrCat("closed-room-lod", sub->last.grid.geometry.lod,
                                                 ".png"));
    ASSERT_TRUE(render::WritePng(*image, png).ok());
    const Rgb smoky_top = MeanOf(*image, top);
    const Rgb clear_floor = MeanOf(*image, floor);
    const Rgb empty_top = MeanOf(*empty, top);
    const Rgb empty_floor = MeanOf(*empty, floor);
    std::printf("lod %d, %zu particles: rendered in %.0f ms; luminance top %.1f (empty room "
                "%.1f), floor %.1f (empty room %.1f); %s\n",
                sub->last.grid.geometry.lod, sub->last.particles.size(), render_ms,
                smoky_top.luminance(), empty_top.luminance(), clear_floor.luminance(),
                empty_floor.luminance(), png.c_str());
    EXPECT_LT(smoky_top.luminance(), empty_top.luminance() - 40.0);  // smoky under the ceiling
    EXPECT_GT(clear_floor.luminance(), empty_floor.luminance() - 20.0);  // clear near the floor
    EXPECT_LT(smoky_top.luminance(), clear_floor.luminance() - 30.0);
    if (std::getenv("SMOKE_E2E_OUT") == nullptr) std::filesystem::remove(png);
  }

  EXPECT_EQ(server.Stop(), 0) << "smoke-server did not stop cleanly; log: " << log;
  if (std::getenv("SMOKE_E2E_OUT") == nullptr) std::filesystem::remove(log);
}

}  // namespace
}  // namespace smoke
