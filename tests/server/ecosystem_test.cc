// The ecosystem around the service: grpc.health.v1, server reflection, the Prometheus endpoint,
// graceful shutdown.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "grpcpp/impl/codegen/client_unary_call.h"
#include "grpcpp/impl/codegen/sync_stream.h"
#include "gtest/gtest.h"
#include "tests/server/test_server.h"

namespace smoke::testing {
namespace {

using ::testing::HasSubstr;

// grpc.health.v1.Health/Check with raw bytes: HealthCheckRequest{service = `service`}; returns
// the serving status field (1 SERVING, 2 NOT_SERVING) or -1 on error.
int HealthStatus(const std::shared_ptr<grpc::Channel>& channel, const std::string& service) {
  std::string request;
  if (!service.empty()) {
    request.push_back(0x0a);
    request.push_back(static_cast<char>(service.size()));
    request += service;
  }
  grpc::Slice slice(request);
  grpc::ByteBuffer in(&slice, 1);
  grpc::ByteBuffer out;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  grpc::Status status = grpc::internal::BlockingUnaryCall<grpc::ByteBuffer, grpc::ByteBuffer>(
      channel.get(),
      grpc::internal::RpcMethod("/grpc.health.v1.Health/Check",
                                grpc::internal::RpcMethod::NORMAL_RPC),
      &context, in, &out);
  if (!status.ok()) return -1;
  std::vector<grpc::Slice> slices;
  if (!out.Dump(&slices).ok()) return -1;
  std::string bytes;
  for (const auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  if (bytes.size() == 2 && bytes[0] == 0x08) return bytes[1];
  return bytes.empty() ? 0 : -1;
}

std::string HttpGet(int port, const std::string& path) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    return "";
  }
  const std::string request = absl::StrCat("GET ", path, " HTTP/1.0\r\n\r\n");
  ::send(fd, request.data(), request.size(), 0);
  std::string response;
  char buf[4096];
  ssize_t n;
  while ((n = ::recv(fd, buf, sizeof(buf), 0)) > 0) response.append(buf, static_cast<size_t>(n));
  ::close(fd);
  return response;
}

TEST(EcosystemTest, HealthIsServingUntilShutdown) {
  TestServer server;
  EXPECT_EQ(HealthStatus(server.channel(), ""), 1);
  EXPECT_EQ(HealthStatus(server.channel(), "smoke.v1.SmokeService"), 1);
}

TEST(EcosystemTest, ReflectionListsTheService) {
  TestServer server;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  std::unique_ptr<grpc::ClientReaderWriter<grpc::ByteBuffer, grpc::ByteBuffer>> stream(
      grpc::internal::ClientReaderWriterFactory<grpc::ByteBuffer, grpc::ByteBuffer>::Create(
          server.channel().get(),
          grpc::internal::RpcMethod("/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
                                    grpc::internal::RpcMethod::BIDI_STREAMING),
          &context));
  // ServerReflectionRequest{list_services = ""} (field 7).
  const std::string request("\x3a\x00", 2);
  grpc::Slice slice(request);
  ASSERT_TRUE(stream->Write(grpc::ByteBuffer(&slice, 1)));
  stream->WritesDone();
  grpc::ByteBuffer response;
  ASSERT_TRUE(stream->Read(&response));
  std::vector<grpc::Slice> slices;
  ASSERT_TRUE(response.Dump(&slices).ok());
  std::string bytes;
  for (const auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  EXPECT_THAT(bytes, HasSubstr("smoke.v1.SmokeService"));
  EXPECT_THAT(bytes, HasSubstr("grpc.health.v1.Health"));
  while (stream->Read(&response)) {
  }
  EXPECT_TRUE(stream->Finish().ok());
}

TEST(EcosystemTest, PrometheusMetricsCountFrames) {
  TestServer server;
  auto stub = server.Stub();
  // At real time: 20 frames/s per subscriber, which both writers keep up with even under TSan
  // (at time scale 10, 200 frames/s, a writer that fell behind dropped frames, and sent fell
  // below twice encoded: 45 sent for 48 encoded in one TSan run).
  CreateRoom(*stub, "r", SmallScenario());
  {
    Subscriber a(*stub, SubscribeRequest("r", {smoke::v1::CHANNEL_GRID}, 20.0));
    Subscriber b(*stub, SubscribeRequest("r", {smoke::v1::CHANNEL_GRID}, 20.0));
    ASSERT_TRUE(a.WaitForFrames(10));
    ASSERT_TRUE(b.WaitForFrames(10));
    // Counters at a point where both subscribers are streaming (the first may have had frames
    // to itself before the second joined, each encoded for one), then ten frames later.
    auto value_in = [](const std::string& text, const std::string& name) {
      const size_t at = text.find("\n" + name + " ");
      return at == std::string::npos ? -1.0 : std::stod(text.substr(at + name.size() + 2));
    };
    const std::string before = HttpGet(server.server().metrics_port(), "/metrics");
    ASSERT_TRUE(a.WaitForFrames(a.frames().size() + 10));
    ASSERT_TRUE(b.WaitForFrames(b.frames().size() + 10));
    const std::string text = HttpGet(server.server().metrics_port(), "/metrics");
    EXPECT_THAT(text, HasSubstr("HTTP/1.0 200 OK"));
    EXPECT_THAT(text, HasSubstr("text/plain; version=0.0.4"));
    EXPECT_THAT(text, HasSubstr("\nsmoke_rooms 1\n"));
    EXPECT_THAT(text, HasSubstr("\nsmoke_subscribers 2\n"));
    EXPECT_THAT(text, HasSubstr("smoke_step_seconds_bucket{le=\"+Inf\"}"));
    EXPECT_THAT(text, HasSubstr("smoke_encode_seconds_count"));
    // Two subscribers, one setting: about twice as many frames sent as encoded meanwhile.
    auto grew = [&](const std::string& name) {
      return value_in(text, name) - value_in(before, name);
    };
    EXPECT_GT(grew("smoke_frames_encoded_total"), 0.0);
    EXPECT_GT(grew("smoke_frames_sent_total"), 1.5 * grew("smoke_frames_encoded_total"));
    EXPECT_GT(value_in(text, "smoke_bytes_sent_total"), 0.0);
  }
  EXPECT_THAT(HttpGet(server.server().metrics_port(), "/other"), HasSubstr("404"));
}

TEST(EcosystemTest, MalformedSubscribeBytesAreInvalidArgument) {
  TestServer server;
  grpc::ClientContext context;
  context.AddMetadata("authorization", std::string("Bearer ") + kObserverToken);
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  const std::string garbage("\x0a\xff\xff\xff\xff\x0f", 6);  // a length past the end
  grpc::Slice slice(garbage);
  std::unique_ptr<grpc::ClientReader<grpc::ByteBuffer>> reader(
      grpc::internal::ClientReaderFactory<grpc::ByteBuffer>::Create(
          server.channel().get(),
          grpc::internal::RpcMethod("/smoke.v1.SmokeService/Subscribe",
                                    grpc::internal::RpcMethod::SERVER_STREAMING),
          &context, grpc::ByteBuffer(&slice, 1)));
  grpc::ByteBuffer response;
  EXPECT_FALSE(reader->Read(&response));
  const grpc::Status status = reader->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("request"));
  EXPECT_EQ(HealthStatus(server.channel(), ""), 1) << "the server still serves";
}

TEST(EcosystemTest, ShutdownEndsStreamsWithUnavailableAndStopsServing) {
  TestServer server;
  auto stub = server.Stub();
  CreateRoom(*stub, "r", SmallScenario(), 10.0);
  Subscriber sub(*stub, SubscribeRequest("r", {smoke::v1::CHANNEL_METRICS}, 20.0));
  ASSERT_TRUE(sub.WaitForFrames(2));
  server.Shutdown();
  const grpc::Status end = sub.Finish();
  EXPECT_EQ(end.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_THAT(end.error_message(), HasSubstr("shutting down"));
  EXPECT_NE(HealthStatus(server.channel(), ""), 1);
}

}  // namespace
}  // namespace smoke::testing
