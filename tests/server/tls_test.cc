// TLS with a certificate made at test time by the openssl CLI, optionally with client
// certificates; and the rules that keep plaintext explicit and on loopback.
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/server/test_server.h"
#include "tests/support/status_matchers.h"

namespace smoke::testing {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A self-signed certificate for "localhost" and 127.0.0.1: <dir>/<name>.crt and .key.
bool MakeCertificate(const TempDir& dir, const std::string& name) {
  const std::string command = absl::StrCat(
      SMOKE_OPENSSL, " req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost",
      " -addext subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout ", dir.path(), "/", name,
      ".key -out ", dir.path(), "/", name, ".crt 2>/dev/null");
  return std::system(command.c_str()) == 0;
}

class TlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::string(SMOKE_OPENSSL).empty() || std::string(SMOKE_OPENSSL).find("NOTFOUND") != std::string::npos) {
      GTEST_SKIP() << "no openssl CLI";
    }
    ASSERT_TRUE(MakeCertificate(dir_, "server"));
    ASSERT_TRUE(MakeCertificate(dir_, "client"));
    tokens_ = dir_.Write("tokens", absl::StrCat(kInstructorToken, " instructor alice\n"));
  }

  service::SmokeServerOptions Options() const {
    service::SmokeServerOptions options;
    options.listen_address = "127.0.0.1:0";
    options.tls_cert_file = dir_.path() + "/server.crt";
    options.tls_key_file = dir_.path() + "/server.key";
    options.token_file = tokens_;
    options.sim.default_backend = smoke::v1::BACKEND_CPU;
    options.shutdown_grace = absl::Seconds(1);
    return options;
  }

  std::unique_ptr<smoke::v1::SmokeService::Stub> TlsStub(const std::string& address,
                                                         bool client_cert) const {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = ReadText(dir_.path() + "/server.crt");
    if (client_cert) {
      ssl.pem_private_key = ReadText(dir_.path() + "/client.key");
      ssl.pem_cert_chain = ReadText(dir_.path() + "/client.crt");
    }
    grpc::ChannelArguments args;
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    return smoke::v1::SmokeService::NewStub(
        grpc::CreateCustomChannel(address, grpc::SslCredentials(ssl), args));
  }

  TempDir dir_;
  std::string tokens_;
};

TEST_F(TlsTest, ServesOverTlsAndRefusesPlaintext) {
  TestServer server(Options());
  ASSERT_TRUE(server.server().tls());
  const std::string address = absl::StrCat("localhost:", server.server().port());
  auto stub = TlsStub(address, false);
  smoke::v1::ListRoomsResponse list;
  grpc::Status status = stub->ListRooms(Context().get(), {}, &list);
  EXPECT_TRUE(status.ok()) << status.error_message();

  auto plain = smoke::v1::SmokeService::NewStub(
      grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  auto context = Context();
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
  EXPECT_EQ(plain->ListRooms(context.get(), {}, &list).error_code(),
            grpc::StatusCode::UNAVAILABLE);
}

TEST_F(TlsTest, ClientCertificatesWhenRequired) {
  service::SmokeServerOptions options = Options();
  options.tls_client_ca_file = dir_.path() + "/client.crt";
  TestServer server(options);
  const std::string address = absl::StrCat("localhost:", server.server().port());
  smoke::v1::ListRoomsResponse list;
  auto with_cert = TlsStub(address, true);
  grpc::Status status = with_cert->ListRooms(Context().get(), {}, &list);
  EXPECT_TRUE(status.ok()) << status.error_message();
  auto without = TlsStub(address, false);
  auto context = Context();
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
  EXPECT_EQ(without->ListRooms(context.get(), {}, &list).error_code(),
            grpc::StatusCode::UNAVAILABLE);
}

TEST(ServerOptionsTest, PlaintextMustBeExplicitAndLoopback) {
  service::SmokeServerOptions options;
  options.listen_address = "127.0.0.1:0";
  EXPECT_THAT(service::SmokeServer::Start(options),
              StatusIs(absl::StatusCode::kInvalidArgument, "--tls_cert_file"));
  options.insecure = true;
  options.listen_address = "0.0.0.0:0";
  EXPECT_THAT(service::SmokeServer::Start(options),
              StatusIs(absl::StatusCode::kInvalidArgument, "must be loopback"));
  options.insecure = false;
  options.tls_cert_file = "/nonexistent.crt";
  options.tls_key_file = "/nonexistent.key";
  EXPECT_THAT(service::SmokeServer::Start(options),
              StatusIs(absl::StatusCode::kInvalidArgument, "--token_file"));
}

}  // namespace
}  // namespace smoke::testing
