// The breaks of issue #22 ("Hardening the service"), each as a regression test: log injection
// and log floods, the metrics endpoint against slow clients, state files that are not regular
// files, a signal during the restore, reflection, TLS key pairs, token files. (Sizes and dt_s
// are rows of bad_request_test.cc and scenario_validator_test.cc.)
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "grpcpp/generic/generic_stub.h"
#include "gtest/gtest.h"
#include "server/service/metrics_http_server.h"
#include "server/service/service_log.h"
#include "server/service/smoke_service.h"
#include "server/service/state_store.h"
#include "server/service/token_store.h"
#include "tests/server/test_server.h"
#include "tests/support/fake_clock.h"
#include "tests/support/status_matchers.h"

namespace smoke::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// --- Logging -------------------------------------------------------------------------------

TEST(LogSafeTest, EscapesControlBytesAndCutsLongText) {
  EXPECT_EQ(service::LogSafe("room-1"), "room-1");
  EXPECT_EQ(service::LogSafe("a\nb\x01\"c"), "a\\nb\\x01\\\"c");
  const std::string escaped = service::LogSafe(std::string(3 << 20, 'x'));
  EXPECT_EQ(escaped, absl::StrCat(std::string(64, 'x'), "...(3145728 bytes)"));
}

TEST(LogRateLimiterTest, AllowsABurstPerWindowAndCountsTheRest) {
  FakeClock clock;
  service::LogRateLimiter limiter(3, absl::Seconds(1), &clock);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(limiter.Allow(), 0u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(limiter.Allow(), std::nullopt);
  clock.Advance(absl::Milliseconds(999));
  EXPECT_EQ(limiter.Allow(), std::nullopt);
  clock.Advance(absl::Milliseconds(1));
  EXPECT_EQ(limiter.Allow(), 101u) << "the next line says how many were dropped";
  EXPECT_EQ(limiter.Allow(), 0u);
}

// Runs `body` with the server log on and returns what it wrote to stderr.
template <typename Body>
std::string CapturedLog(Body&& body) {
  service::SetLogQuiet(false);
  ::testing::internal::CaptureStderr();
  body();
  std::string log = ::testing::internal::GetCapturedStderr();
  service::SetLogQuiet(std::getenv("SMOKE_TEST_LOG") == nullptr);
  return log;
}

std::vector<std::string> LinesWith(const std::string& log, absl::string_view what) {
  std::vector<std::string> lines;
  for (absl::string_view line : absl::StrSplit(log, '\n')) {
    if (absl::StrContains(line, what)) lines.emplace_back(line);
  }
  return lines;
}

grpc::Status CreateWithId(smoke::v1::SmokeService::Stub& stub, const std::string& room_id,
                          const std::string& token) {
  smoke::v1::CreateRoomRequest request;
  request.set_room_id(room_id);
  *request.mutable_scenario() = SmallScenario();
  smoke::v1::RoomInfo info;
  return stub.CreateRoom(Context(token).get(), request, &info);
}

constexpr char kForgedId[] = "x\n2026-12-14T09:30:00.000Z smoke-server: FORGED line";

// Before: the raw room id was logged before authentication, so an anonymous caller wrote forged
// lines, as many as it liked (2.5 MB in 5 s from one thread).
TEST(LogInjectionTest, AnonymousCallersCannotForgeOrFloodTheLog) {
  FakeClock clock;  // the limiter's window never passes: the count is exact
  TestServerOptions options;
  options.clock = &clock;
  TestServer server(options);
  auto stub = server.Stub();
  const std::string log = CapturedLog([&] {
    for (int i = 0; i < 60; ++i) {
      EXPECT_EQ(CreateWithId(*stub, kForgedId, "").error_code(),
                grpc::StatusCode::UNAUTHENTICATED);
    }
  });
  EXPECT_THAT(log, Not(HasSubstr("\n2026-12-14T09:30:00.000Z smoke-server: FORGED")));
  EXPECT_THAT(log, Not(HasSubstr("FORGED"))) << "nothing of the request before authentication";
  EXPECT_EQ(LinesWith(log, "CreateRoom").size(),
            static_cast<size_t>(service::SmokeServiceImpl::kAuthFailureLogBurst));
}

TEST(LogInjectionTest, AuthenticatedRequestStringsAreEscaped) {
  TestServer server;
  auto stub = server.Stub();
  const std::string log = CapturedLog([&] {
    EXPECT_EQ(CreateWithId(*stub, kForgedId, kInstructorToken).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  });
  EXPECT_THAT(log, Not(HasSubstr("\n2026-12-14T09:30:00.000Z smoke-server: FORGED")));
  const std::vector<std::string> lines = LinesWith(log, "CreateRoom");
  ASSERT_EQ(lines.size(), 1u) << log;
  EXPECT_THAT(lines[0],
              HasSubstr("CreateRoom \"x\\n2026-12-14T09:30:00.000Z smoke-server: FORGED"));
  EXPECT_THAT(lines[0], HasSubstr("by alice"));
}

// --- Metrics endpoint ----------------------------------------------------------------------

// A TCP connection to 127.0.0.1:port; -1 on failure.
int Connect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &addr.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Everything the server sends on `fd` until it closes (or 20 s of real time pass).
std::string ReadAll(int fd) {
  std::string out;
  char buf[4096];
  const absl::Time give_up = absl::Now() + absl::Seconds(20);
  while (absl::Now() < give_up) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
    if (n <= 0) break;
    out.append(buf, static_cast<size_t>(n));
  }
  return out;
}

std::string Scrape(int port, const std::string& request = "GET /metrics HTTP/1.0\r\n\r\n") {
  const int fd = Connect(port);
  if (fd < 0) return "";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string out = ReadAll(fd);
  ::close(fd);
  return out;
}

// A client that sends "GET /metrics HTTP/1.0\r\n" a byte every `every`, never ending its head.
class Slowloris {
 public:
  Slowloris(int port, absl::Duration every) : fd_(Connect(port)) {
    thread_ = std::thread([this, every] {
      const std::string text = "GET /metrics HTTP/1.0\r\nX-Slow: ";
      for (size_t i = 0; !stop_.load(); ++i) {
        const char c = i < text.size() ? text[i] : 'a';
        if (::send(fd_, &c, 1, MSG_NOSIGNAL) != 1) {
          closed_.store(true);
          return;
        }
        absl::SleepFor(every);
      }
    });
  }
  ~Slowloris() {
    stop_.store(true);
    thread_.join();
    ::close(fd_);
  }
  // Waits until the server closed the connection (true) or 20 s passed.
  bool WaitClosed() {
    const absl::Time give_up = absl::Now() + absl::Seconds(20);
    while (absl::Now() < give_up) {
      if (closed_.load()) return true;
      char c;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) > 0 && ::recv(fd_, &c, 1, MSG_DONTWAIT) == 0) return true;
    }
    return false;
  }

 private:
  const int fd_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> closed_{false};
  std::thread thread_;
};

absl::StatusOr<std::unique_ptr<service::MetricsHttpServer>> StartMetrics(
    absl::Duration deadline, int max_connections = 8) {
  service::MetricsHttpServer::Options options;
  options.read_deadline = deadline;
  options.max_connections = max_connections;
  return service::MetricsHttpServer::Start("127.0.0.1", 0, options,
                                           [] { return std::string("smoke_up 1\n"); });
}

// Before: one connection sending a byte every 1.5 s held the only serving thread, so every
// scrape waited, and the process outlived SIGTERM by 30 s.
TEST(MetricsHttpServerTest, ASlowClientBlocksNoOtherScrape) {
  auto http = StartMetrics(absl::Hours(1));  // the slow client's deadline never comes here
  ASSERT_THAT(http, IsOk());
  Slowloris slow((*http)->port(), absl::Milliseconds(20));
  for (int i = 0; i < 3; ++i) {
    const std::string answer = Scrape((*http)->port());
    EXPECT_THAT(answer, HasSubstr("200 OK"));
    EXPECT_THAT(answer, HasSubstr("smoke_up 1"));
  }
}

TEST(MetricsHttpServerTest, TheDeadlineIsForTheWholeRequestNotEachByte) {
  auto http = StartMetrics(absl::Milliseconds(200));
  ASSERT_THAT(http, IsOk());
  Slowloris slow((*http)->port(), absl::Milliseconds(20));  // ten bytes per deadline
  EXPECT_TRUE(slow.WaitClosed());
  EXPECT_THAT(Scrape((*http)->port()), HasSubstr("200 OK"));
}

TEST(MetricsHttpServerTest, StopDoesNotWaitForASlowClient) {
  auto http = StartMetrics(absl::Hours(1));
  ASSERT_THAT(http, IsOk());
  Slowloris slow((*http)->port(), absl::Milliseconds(20));
  ASSERT_THAT(Scrape((*http)->port()), HasSubstr("200 OK"));  // the slow one is connected
  const absl::Time start = absl::Now();
  http->reset();
  // A bound, not a measurement: the server waits for no client (the deadline is an hour).
  EXPECT_LT(absl::Now() - start, absl::Seconds(10));
  EXPECT_TRUE(slow.WaitClosed());
}

TEST(MetricsHttpServerTest, ConnectionsOverTheCapAreAnswered503) {
  auto http = StartMetrics(absl::Hours(1), /*max_connections=*/2);
  ASSERT_THAT(http, IsOk());
  Slowloris a((*http)->port(), absl::Milliseconds(20));
  Slowloris b((*http)->port(), absl::Milliseconds(20));
  // Both slow clients hold their slots once accepted; a scrape then finds the server full.
  std::string answer;
  const absl::Time give_up = absl::Now() + absl::Seconds(20);
  while (absl::Now() < give_up) {
    answer = Scrape((*http)->port());
    if (absl::StrContains(answer, "503")) break;
  }
  EXPECT_THAT(answer, HasSubstr("503 Service Unavailable"));
}

TEST(MetricsHttpServerTest, OversizedRequestHeadIs431) {
  auto http = StartMetrics(absl::Seconds(10));
  ASSERT_THAT(http, IsOk());
  EXPECT_THAT(Scrape((*http)->port(), "GET /metrics HTTP/1.0\r\nX: " + std::string(9000, 'a')),
              HasSubstr("431"));
  EXPECT_THAT(Scrape((*http)->port(), "POST /metrics HTTP/1.0\r\n\r\n"), HasSubstr("405"));
  EXPECT_THAT(Scrape((*http)->port(), "GET / HTTP/1.0\r\n\r\n"), HasSubstr("404"));
}

// --- State files ---------------------------------------------------------------------------

smoke::v1::RoomStateFile StateOf(const std::string& room_id) {
  smoke::v1::RoomStateFile state;
  state.set_room_id(room_id);
  return state;
}

// Before: a FIFO named like a state file hung the start-up for ever, and links were followed.
TEST(StateStoreTest, AFifoOrALinkNamedLikeAStateFileIsMovedAsideNotOpened) {
  TempDir dir;
  auto store = service::StateStore::Open(dir.path());
  ASSERT_THAT(store, IsOk());
  const std::string fifo = (*store)->PathOf("fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  absl::StatusOr<std::string> bytes = service::EncodeStateFile(StateOf("link"));
  ASSERT_THAT(bytes, IsOk());
  const std::string target = dir.Write("elsewhere", *bytes);
  const std::string link = (*store)->PathOf("link");
  ASSERT_EQ(::symlink(target.c_str(), link.c_str()), 0);
  ASSERT_THAT((*store)->Save(StateOf("good")), IsOk());

  const service::StateStore::Loaded loaded = (*store)->LoadAll();
  ASSERT_EQ(loaded.rooms.size(), 1u);
  EXPECT_EQ(loaded.rooms[0].room_id(), "good");
  ASSERT_EQ(loaded.problems.size(), 2u);
  EXPECT_THAT(loaded.problems[0], HasSubstr("not a regular file (a FIFO)"));
  EXPECT_THAT(loaded.problems[1], HasSubstr("a symbolic link"));
  EXPECT_TRUE(std::filesystem::exists(fifo + ".corrupt"));
  EXPECT_TRUE(std::filesystem::is_symlink(link + ".corrupt"));
  EXPECT_TRUE(std::filesystem::exists(target)) << "the link's target is left alone";
}

TEST(StateStoreTest, SaveReplacesALinkPlantedAtItsTemporaryName) {
  TempDir dir;
  auto store = service::StateStore::Open(dir.path());
  ASSERT_THAT(store, IsOk());
  const std::string victim = dir.Write("victim", "keep me");
  const std::string tmp = (*store)->PathOf("r") + ".tmp";
  ASSERT_EQ(::symlink(victim.c_str(), tmp.c_str()), 0);
  ASSERT_THAT((*store)->Save(StateOf("r")), IsOk());
  std::ifstream in(victim);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "keep me");
  EXPECT_THAT((*store)->Load((*store)->PathOf("r")), IsOk());
}

TEST(StateRestoreTest, AServerStartsPastAFifoInItsStateDirectory) {
  TempDir state;
  ASSERT_EQ(::mkfifo((state.path() + "/room-stuck.smokestate").c_str(), 0600), 0);
  service::SmokeServerOptions options;
  options.listen_address = "127.0.0.1:0";
  options.insecure = true;
  options.sim.default_backend = smoke::v1::BACKEND_CPU;
  options.shutdown_grace = absl::Seconds(1);
  options.state_dir = state.path();
  TestServer server(options);  // before the fix: never returned
  smoke::v1::ListRoomsResponse list;
  EXPECT_TRUE(server.Stub()->ListRooms(Context("").get(), {}, &list).ok());
  EXPECT_TRUE(std::filesystem::exists(state.path() + "/room-stuck.smokestate.corrupt"));
}

// A signal during the restore (smoke_server_main.cc sets stop_requested from its first line):
// Start stops, saves nothing and says Cancelled, and the saved rooms are left as they were.
TEST(StateRestoreTest, AStopRequestedDuringTheRestoreCancelsTheStart) {
  TempDir state;
  {
    service::SmokeServerOptions options;
    options.listen_address = "127.0.0.1:0";
    options.insecure = true;
    options.sim.default_backend = smoke::v1::BACKEND_CPU;
    options.shutdown_grace = absl::Seconds(1);
    options.state_dir = state.path();
    TestServer server(options);
    CreateRoom(*server.Stub(), "saved", SmallScenario(), 1.0, /*paused=*/true);
  }
  const std::string file = state.path() + "/room-saved.smokestate";
  ASSERT_TRUE(std::filesystem::exists(file));
  const auto written = std::filesystem::last_write_time(file);

  std::atomic<bool> stop{true};
  service::SmokeServerOptions options;
  options.listen_address = "127.0.0.1:0";
  options.insecure = true;
  options.sim.default_backend = smoke::v1::BACKEND_CPU;
  options.state_dir = state.path();
  options.stop_requested = &stop;
  EXPECT_THAT(service::SmokeServer::Start(options),
              StatusIs(absl::StatusCode::kCancelled, "stopped by a signal"));
  EXPECT_EQ(std::filesystem::last_write_time(file), written) << "nothing was saved";
}

// --- Reflection ----------------------------------------------------------------------------

// Whether the server answers grpc.reflection's ServerReflectionInfo (list_services).
bool ReflectionAnswers(const std::shared_ptr<grpc::Channel>& channel) {
  grpc::GenericStub stub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::CompletionQueue cq;
  auto call = stub.PrepareCall(&context, "/grpc.reflection.v1alpha.ServerReflection/"
                                         "ServerReflectionInfo", &cq);
  void* tag = nullptr;
  bool ok = false;
  call->StartCall(reinterpret_cast<void*>(1));
  cq.Next(&tag, &ok);
  const std::string list_services("\x3a\x00", 2);  // field 7 (list_services), ""
  grpc::Slice slice(list_services);
  grpc::ByteBuffer request(&slice, 1);
  call->Write(request, reinterpret_cast<void*>(2));
  cq.Next(&tag, &ok);
  grpc::ByteBuffer response;
  call->Read(&response, reinterpret_cast<void*>(3));
  cq.Next(&tag, &ok);
  const bool answered = ok;
  context.TryCancel();
  grpc::Status status;
  call->Finish(&status, reinterpret_cast<void*>(4));
  while (cq.Next(&tag, &ok) && tag != reinterpret_cast<void*>(4)) {
  }
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
  return answered;
}

TEST(ReflectionTest, OnByDefaultOnlyWithInsecure) {
  TestServer insecure;  // --insecure, reflection unset
  EXPECT_TRUE(ReflectionAnswers(insecure.channel()));

  service::SmokeServerOptions options;
  options.listen_address = "127.0.0.1:0";
  options.insecure = true;
  options.reflection = false;
  options.sim.default_backend = smoke::v1::BACKEND_CPU;
  options.shutdown_grace = absl::Seconds(1);
  TestServer off(options);
  EXPECT_FALSE(ReflectionAnswers(off.channel()));
  EXPECT_TRUE(ReflectionAnswers(insecure.channel())) << "each server decides for itself";
}

// --- Token files ---------------------------------------------------------------------------

TEST(TokenFileTest, OneOthersCanReadIsRefused) {
  TempDir dir;
  const std::string path =
      dir.Write("tokens", absl::StrCat(kInstructorToken, " instructor alice\n"));
  ASSERT_THAT(service::TokenStore::LoadFile(path), IsOk());  // 0600
  ::chmod(path.c_str(), 0640);
  EXPECT_THAT(service::TokenStore::LoadFile(path), IsOk()) << "a group may read it (fsGroup)";
  ::chmod(path.c_str(), 0440);
  EXPECT_THAT(service::TokenStore::LoadFile(path), IsOk());
  ::chmod(path.c_str(), 0644);
  EXPECT_THAT(service::TokenStore::LoadFile(path),
              StatusIs(absl::StatusCode::kInvalidArgument, "the token file has mode 0644"));
  ::chmod(path.c_str(), 0660);
  EXPECT_THAT(service::TokenStore::LoadFile(path),
              StatusIs(absl::StatusCode::kInvalidArgument, "its group no write"));
  EXPECT_THAT(service::TokenStore::LoadFile(dir.path()),
              StatusIs(absl::StatusCode::kInvalidArgument, "not a regular file"));
}

TEST(TokenFileTest, ShortOrUnprintableTokensAreRefused) {
  EXPECT_THAT(service::TokenStore::Parse("a instructor\n", "t"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "t:1: token shorter than 16 characters (1)"));
  EXPECT_THAT(service::TokenStore::Parse("0123456789abcdef\x01 observer\n", "t"),
              StatusIs(absl::StatusCode::kInvalidArgument, "t:1: a token is printable ASCII"));
  EXPECT_THAT(service::TokenStore::Parse("0123456789abcdef observer\n", "t"), IsOk());
}

// --- TLS -----------------------------------------------------------------------------------

bool MakeKeyPair(const TempDir& dir, const std::string& name) {
  const std::string command = absl::StrCat(
      SMOKE_OPENSSL, " req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost -keyout ",
      dir.path(), "/", name, ".key -out ", dir.path(), "/", name, ".crt 2>/dev/null");
  return std::system(command.c_str()) == 0;
}

// Before: "--listen: cannot listen on ...", which sent operators after the address.
TEST(TlsKeyPairTest, AKeyThatIsNotTheCertificatesIsNamed) {
  if (std::string(SMOKE_OPENSSL).empty() ||
      std::string(SMOKE_OPENSSL).find("NOTFOUND") != std::string::npos) {
    GTEST_SKIP() << "no openssl CLI";
  }
  TempDir dir;
  ASSERT_TRUE(MakeKeyPair(dir, "a"));
  ASSERT_TRUE(MakeKeyPair(dir, "b"));
  service::SmokeServerOptions options;
  options.listen_address = "127.0.0.1:0";
  options.tls_cert_file = dir.path() + "/a.crt";
  options.tls_key_file = dir.path() + "/b.key";
  options.token_file = dir.Write("tokens", absl::StrCat(kInstructorToken, " instructor alice\n"));
  EXPECT_THAT(service::SmokeServer::Start(options),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       absl::StrCat("--tls_key_file: the private key in \"", dir.path(),
                                    "/b.key\" does not match the certificate in \"", dir.path(),
                                    "/a.crt\"")));
  options.tls_key_file = dir.Write("garbage.key", "not a key");
  EXPECT_THAT(service::SmokeServer::Start(options),
              StatusIs(absl::StatusCode::kInvalidArgument, "holds no PEM private key"));
  options.tls_key_file = dir.path() + "/a.key";
  options.tls_cert_file = dir.path() + "/a.key";
  EXPECT_THAT(service::SmokeServer::Start(options),
              StatusIs(absl::StatusCode::kInvalidArgument, "holds no PEM certificate"));
}

}  // namespace
}  // namespace smoke::testing

namespace smoke::testing {
namespace {

// --- Request bytes ---------------------------------------------------------------------------

// A unary call of `method` with `bytes` as its request; the status.
grpc::Status RawCall(const std::shared_ptr<grpc::Channel>& channel, const std::string& method,
                     const std::string& bytes, const std::string& token) {
  grpc::GenericStub stub(channel);
  grpc::ClientContext context;
  if (!token.empty()) context.AddMetadata("authorization", absl::StrCat("Bearer ", token));
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::Slice slice(bytes);
  grpc::ByteBuffer request(&slice, 1);
  grpc::ByteBuffer response;
  grpc::Status status;
  absl::Notification done;
  stub.UnaryCall(&context, method, grpc::StubOptions(), &request, &response,
                 [&](grpc::Status s) {
                   status = std::move(s);
                   done.Notify();
                 });
  done.WaitForNotification();
  return status;
}

// Before: UNIMPLEMENTED with an empty message, from gRPC's generated handler.
TEST(RequestBytesTest, UnparsableBytesGetInvalidArgumentNamingTheType) {
  TestServer server;
  const std::string garbage("\xff\xff\xff\xff", 4);
  grpc::Status status =
      RawCall(server.channel(), "/smoke.v1.SmokeService/CreateRoom", garbage, kInstructorToken);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), "request: 4 bytes that are not a smoke.v1.CreateRoomRequest");
  status = RawCall(server.channel(), "/smoke.v1.SmokeService/GetRoomStatus", garbage,
                   kObserverToken);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("smoke.v1.GetRoomStatusRequest"));
  // Authorised first, as every call.
  status = RawCall(server.channel(), "/smoke.v1.SmokeService/CreateRoom", garbage, "");
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  // Bytes that parse are served as before.
  smoke::v1::ListRoomsRequest list;
  EXPECT_TRUE(RawCall(server.channel(), "/smoke.v1.SmokeService/ListRooms",
                      list.SerializeAsString(), kObserverToken)
                  .ok());
}

// --- Shutdown ------------------------------------------------------------------------------

// Clients retry UNAVAILABLE, not CANCELLED: the streams open at shutdown end UNAVAILABLE, and
// so does a call that reaches the service once it is shutting down. (A call racing gRPC's own
// shutdown of the server, arriving as it stops, can still get CANCELLED from gRPC core: about
// one in 10^4 calls of clients calling in a tight loop through a shutdown; docs/limits.md.)
TEST(ShutdownTest, OpenStreamsEndUnavailable) {
  TestServer server;
  CreateRoom(*server.Stub(), "r", SmallScenario(), 1.0, /*paused=*/true);
  std::vector<std::unique_ptr<Subscriber>> subscribers;
  std::vector<std::unique_ptr<smoke::v1::SmokeService::Stub>> stubs;
  for (int i = 0; i < 3; ++i) {
    stubs.push_back(server.SeparateStub());
    subscribers.push_back(std::make_unique<Subscriber>(
        *stubs.back(), SubscribeRequest("r", {smoke::v1::CHANNEL_METRICS})));
  }
  // Each stream is open once the room counts it.
  const absl::Time give_up = absl::Now() + absl::Seconds(20);
  while (RoomStatusOf(*server.Stub(), "r").subscribers() < 3 && absl::Now() < give_up) {
    absl::SleepFor(absl::Milliseconds(1));
  }
  server.Shutdown();
  for (auto& subscriber : subscribers) {
    const grpc::Status status = subscriber->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE) << status.error_message();
    EXPECT_THAT(status.error_message(), HasSubstr("shutting down"));
  }
}

}  // namespace
}  // namespace smoke::testing
