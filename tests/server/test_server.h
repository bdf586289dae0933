// Test support for the smoke-server suites: an in-process SmokeServer on a loopback port with a
// token file (one instructor, one observer token), stubs, small scenarios, and a subscriber that
// reads a Subscribe stream on its own thread.
#ifndef SMOKE_TESTS_SERVER_TEST_SERVER_H_
#define SMOKE_TESTS_SERVER_TEST_SERVER_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "grpcpp/grpcpp.h"
#include "server/clock/clock.h"
#include "server/service/smoke_server.h"
#include "smoke/v1/service.grpc.pb.h"
#include "tests/support/fake_clock.h"

namespace smoke::testing {

inline constexpr char kInstructorToken[] = "instructor-token-0123456789";
inline constexpr char kObserverToken[] = "observer-token-0123456789ab";

// A fresh temporary directory, removed with the object.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  // Writes <dir>/<name>, mode 0600 (a token file must be); its path.
  std::string Write(const std::string& name, const std::string& text) const;

 private:
  std::string path_;
};

// 2 x 2 x 2 m at 0.25 m (512 cells), cpu backend, seed 7: fire "f1" burning at 2000 particles/s,
// fire "f2" not ignited, door "door" closed, probe "p1"; an event at 1 s sets f1 to 4000/s.
smoke::v1::Scenario SmallScenario();
// Adds a space x0..x1 along x, the room's full height and depth, to `room`.
void AddSpanSpace(smoke::v1::Room* room, const std::string& name, double x0, double x1);

struct TestServerOptions {
  bool tokens = true;  // write a token file (else every caller is an instructor)
  int queue_frames = 8;
  int max_rooms = 8;
  Clock* clock = RealClock();  // a FakeClock makes the rooms step only when the test says
};

class TestServer {
 public:
  explicit TestServer(const TestServerOptions& options = {});
  explicit TestServer(const service::SmokeServerOptions& options);
  ~TestServer();

  service::SmokeServer& server() { return *server_; }
  const std::string& address() const { return address_; }
  std::unique_ptr<smoke::v1::SmokeService::Stub> Stub() const;
  std::shared_ptr<grpc::Channel> channel() const { return channel_; }
  // A stub on a channel of its own (its own TCP connection), like a separate client; with
  // `small_window` its HTTP/2 receive window stays at 64 KiB (no BDP probing), so a client
  // that stops reading backs the server up quickly.
  std::unique_ptr<smoke::v1::SmokeService::Stub> SeparateStub(bool small_window = false) const;
  void Shutdown();

 private:
  void Start(const service::SmokeServerOptions& options);
  TempDir dir_;
  std::unique_ptr<service::SmokeServer> server_;
  std::string address_;
  std::shared_ptr<grpc::Channel> channel_;
};

// A ClientContext with the bearer token (none when empty) and a 10 s deadline.
std::unique_ptr<grpc::ClientContext> Context(const std::string& token = kInstructorToken);

// Creates room `id` from `scenario` (instructor) and expects OK.
smoke::v1::RoomInfo CreateRoom(smoke::v1::SmokeService::Stub& stub, const std::string& id,
                               const smoke::v1::Scenario& scenario, double time_scale = 1.0,
                               bool paused = false);

// Reads a Subscribe stream on its own thread; optionally never reads (a stalled client).
class Subscriber {
 public:
  Subscriber(smoke::v1::SmokeService::Stub& stub, const smoke::v1::SubscribeRequest& request,
             const std::string& token = kObserverToken, bool stalled = false);
  ~Subscriber();

  // Waits until `n` frames arrived (true) or `timeout` passed / the stream ended (false).
  bool WaitForFrames(size_t n, absl::Duration timeout = absl::Seconds(20));
  // Waits until a frame of tick >= `tick` arrived (true) or `timeout` passed / the stream ended.
  bool WaitForTick(uint64_t tick, absl::Duration timeout = absl::Seconds(20));
  // Waits for the stream's end; the final status.
  grpc::Status Finish(absl::Duration timeout = absl::Seconds(20));
  void Cancel() { context_.TryCancel(); }
  void Release() { release_.store(true); }  // a stalled subscriber starts reading
  std::vector<smoke::v1::SubscribeResponse> frames() const;
  size_t count() const;

 private:
  grpc::ClientContext context_;
  std::unique_ptr<grpc::ClientReader<smoke::v1::SubscribeResponse>> reader_;
  mutable absl::Mutex mu_;
  std::vector<smoke::v1::SubscribeResponse> frames_ ABSL_GUARDED_BY(mu_);
  bool done_ ABSL_GUARDED_BY(mu_) = false;
  grpc::Status status_ ABSL_GUARDED_BY(mu_);
  std::atomic<bool> release_{false};
  std::thread thread_;
};

// Status of room `id` (expects OK).
smoke::v1::RoomStatus RoomStatusOf(smoke::v1::SmokeService::Stub& stub, const std::string& id);

// Drives room `id` on a server running on `clock` by `steps` steps of `step_wall` of clock time
// each (the step's dt_s over the room's time scale): advances 1 us first, so that due times
// rounded up to whole nanoseconds are reached, then for each step advances `step_wall`, waits
// until the room's status shows the step made and calls `after_each` with the tick reached.
// The waits are for an event, never a bound: a test fails only when one takes 20 s of real
// time. Returns the room's last status.
smoke::v1::RoomStatus AdvanceRoomSteps(
    FakeClock& clock, smoke::v1::SmokeService::Stub& stub, const std::string& id, int steps,
    absl::Duration step_wall, const std::function<void(uint64_t tick)>& after_each = nullptr);

smoke::v1::SubscribeRequest SubscribeRequest(const std::string& room_id,
                                             std::vector<smoke::v1::Channel> channels,
                                             double rate_hz = 10.0);

}  // namespace smoke::testing

#endif  // SMOKE_TESTS_SERVER_TEST_SERVER_H_
