// The real smoke-server binary with --state_dir, killed with SIGKILL (no chance to save) and
// started again on the same port and directory: the room is back with the same id, its
// simulated time goes on from at most 1 s before what a subscriber last saw, the scenario
// events that were still due happen, and the subscriber's reconnect loop gets frames again.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <memory>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "smoke/v1/service.grpc.pb.h"
#include "tests/server/test_server.h"

namespace smoke::testing {
namespace {

// One smoke-server process; SIGKILLed when the object goes.
class ServerProcess {
 public:
  ServerProcess(const std::string& listen, const std::string& state_dir, const std::string& log) {
    int out[2];
    if (pipe(out) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      const int err = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (err >= 0) dup2(err, STDERR_FILENO);
      close(out[0]);
      std::vector<std::string> args = {SMOKE_SERVER_BINARY, "--insecure",        "--listen",
                                        listen,              "--metrics_port",    "-1",
                                        "--backend",         "cpu",               "--state_dir",
                                        state_dir,           "--state_save_interval_s", "0.5"};
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out[1]);
    // "smoke-server listening on 127.0.0.1:PORT..." is the first line on stdout.
    // Kept open until the process is gone, so that a later line never meets a closed pipe.
    in_ = fdopen(out[0], "r");
    FILE* in = in_;
    char line[512];
    if (in != nullptr && std::fgets(line, sizeof(line), in) != nullptr) {
      const std::string text(line);
      const std::string marker = "listening on ";
      const size_t at = text.find(marker);
      if (at != std::string::npos) {
        const std::string rest = text.substr(at + marker.size());
        address_ = rest.substr(0, rest.find_first_of(", \n"));
      }
    }
  }
  ~ServerProcess() { Kill(); }

  const std::string& address() const { return address_; }
  std::string port() const { return address_.substr(address_.rfind(':') + 1); }
  void Kill() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    if (in_ != nullptr) std::fclose(in_);
    in_ = nullptr;
  }

 private:
  pid_t pid_ = -1;
  FILE* in_ = nullptr;
  std::string address_;
};

// A client that keeps a Subscribe stream open: on every end of the stream it waits 100 ms and
// subscribes again, as a game client would.
class ReconnectingSubscriber {
 public:
  ReconnectingSubscriber(std::string address, std::string room_id)
      : address_(std::move(address)), room_id_(std::move(room_id)) {
    thread_ = std::thread([this] { Loop(); });
  }
  ~ReconnectingSubscriber() {
    {
      absl::MutexLock lock(&mu_);
      stop_ = true;
      if (context_ != nullptr) context_->TryCancel();
    }
    thread_.join();
  }

  struct Seen {
    int connection = 0;  // 1 for the first stream that delivered frames, then 2, ...
    double time_s = 0.0;
  };
  std::vector<Seen> seen() const {
    absl::MutexLock lock(&mu_);
    return seen_;
  }
  bool WaitFor(const std::function<bool(const std::vector<Seen>&)>& done,
               absl::Duration timeout) const {
    const absl::Time deadline = absl::Now() + timeout;
    while (absl::Now() < deadline) {
      if (done(seen())) return true;
      absl::SleepFor(absl::Milliseconds(20));
    }
    return false;
  }

 private:
  void Loop() {
    int connections = 0;
    while (true) {
      auto channel = grpc::CreateChannel(address_, grpc::InsecureChannelCredentials());
      auto stub = smoke::v1::SmokeService::NewStub(channel);
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
      {
        absl::MutexLock lock(&mu_);
        if (stop_) return;
        context_ = &context;
      }
      auto reader = stub->Subscribe(&context, SubscribeRequest(room_id_, {smoke::v1::CHANNEL_METRICS}));
      smoke::v1::SubscribeResponse response;
      bool counted = false;
      while (reader->Read(&response)) {
        if (!counted) {
          counted = true;
          ++connections;
        }
        absl::MutexLock lock(&mu_);
        seen_.push_back({connections, response.frame().time_s()});
      }
      (void)reader->Finish();
      {
        absl::MutexLock lock(&mu_);
        context_ = nullptr;
        if (stop_) return;
      }
      absl::SleepFor(absl::Milliseconds(100));
    }
  }

  const std::string address_;
  const std::string room_id_;
  mutable absl::Mutex mu_;
  std::vector<Seen> seen_ ABSL_GUARDED_BY(mu_);
  grpc::ClientContext* context_ ABSL_GUARDED_BY(mu_) = nullptr;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  std::thread thread_;
};

std::string ReadLog(const std::string& path) {
  std::string text;
  if (FILE* f = std::fopen(path.c_str(), "r")) {
    char buffer[4096];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof(buffer), f)) > 0) text.append(buffer, n);
    std::fclose(f);
  }
  return text;
}

smoke::v1::RoomStatus Status(const std::string& address, const std::string& room_id) {
  auto stub = smoke::v1::SmokeService::NewStub(
      grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  smoke::v1::GetRoomStatusRequest request;
  request.set_room_id(room_id);
  smoke::v1::RoomStatus status;
  const grpc::Status rpc = stub->GetRoomStatus(Context("").get(), request, &status);
  EXPECT_TRUE(rpc.ok()) << rpc.error_message();
  return status;
}

bool Burning(const smoke::v1::RoomStatus& status, const std::string& fire) {
  for (const smoke::v1::FireReading& f : status.fires()) {
    if (f.name() == fire) return f.burning();
  }
  return false;
}

TEST(PersistenceServerRestartTest, RoomSurvivesSigkillAndPlaybackGoesOn) {
  TempDir dir;
  const std::string state_dir = dir.path() + "/state";
  const std::string log = dir.path() + "/server.log";
  // SmallScenario (f1 burning, f2 out, door closed, an event at 1 s) plus events due after the
  // kill: f2 ignites at 5 s, the door opens at 5.5 s.
  smoke::v1::Scenario scenario = SmallScenario();
  smoke::v1::Event* ignite = scenario.add_events();
  ignite->set_time_s(5.0);
  ignite->mutable_ignite_fire()->set_fire("f2");
  smoke::v1::Event* door = scenario.add_events();
  door->set_time_s(5.5);
  door->mutable_set_opening()->set_opening("door");
  door->mutable_set_opening()->set_open(true);

  auto first = std::make_unique<ServerProcess>("127.0.0.1:0", state_dir, log);
  ASSERT_FALSE(first->address().empty()) << ReadLog(log);
  const std::string address = first->address();
  {
    auto stub = smoke::v1::SmokeService::NewStub(
        grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
    CreateRoom(*stub, "drill", scenario);
  }
  ReconnectingSubscriber subscriber(address, "drill");
  ASSERT_TRUE(subscriber.WaitFor(
      [](const auto& seen) { return !seen.empty() && seen.back().time_s >= 2.5; },
      absl::Seconds(20)))
      << ReadLog(log);
  EXPECT_FALSE(Burning(Status(address, "drill"), "f2"));
  first->Kill();  // no shutdown, no final save
  double last_seen_s = 0.0;
  for (const auto& s : subscriber.seen()) last_seen_s = std::max(last_seen_s, s.time_s);

  const absl::Time restart = absl::Now();
  ServerProcess second(absl::StrCat("127.0.0.1:", first->port()), state_dir, log);
  ASSERT_EQ(second.address(), address) << ReadLog(log);
  ASSERT_TRUE(subscriber.WaitFor(
      [](const auto& seen) { return !seen.empty() && seen.back().connection == 2; },
      absl::Seconds(20)))
      << "the subscriber did not get frames after the restart\n"
      << ReadLog(log);
  double resumed_s = -1.0;
  for (const auto& s : subscriber.seen()) {
    if (s.connection == 2) {
      resumed_s = s.time_s;
      break;
    }
  }
  std::fprintf(stderr, "last frame before SIGKILL at %.2f s, first after the restart at %.2f s\n",
               last_seen_s, resumed_s);
  EXPECT_GE(resumed_s, last_seen_s - 1.0) << "more than 1 s of simulated time lost";
  // At time scale 1 the restored room steps at most as long as the restart took before the
  // first frame reached the subscriber (a sanitized build starts the process more slowly).
  const double restart_wall_s = absl::ToDoubleSeconds(absl::Now() - restart);
  EXPECT_LT(resumed_s, last_seen_s + 1.0 + restart_wall_s)
      << "the room jumped ahead (restart took " << restart_wall_s << " s)";
  // The events due after the kill still happen.
  ASSERT_TRUE(subscriber.WaitFor(
      [](const auto& seen) { return !seen.empty() && seen.back().time_s >= 6.0; },
      absl::Seconds(20)));
  const smoke::v1::RoomStatus status = Status(address, "drill");
  EXPECT_TRUE(Burning(status, "f2"));
  ASSERT_EQ(status.openings_size(), 1);
  EXPECT_TRUE(status.openings(0).open());
  EXPECT_TRUE(absl::StrContains(ReadLog(log), "state: restored room drill")) << ReadLog(log);
}

}  // namespace
}  // namespace smoke::testing
