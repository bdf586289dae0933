// Connection: one gRPC channel to a smoke-server plus the caller's bearer token. Every client
// piece (the replica's subscriber, smoke-client, smoke-scenario) connects through it, so TLS and
// token handling are written once.
//
//   ConnectionOptions options;
//   options.address = "training-1:50051";
//   options.tls_ca_file = "ca.pem";             // or options.insecure = true on loopback
//   options.token = "instructor-token-0123456789";
//   absl::StatusOr<Connection> connection = Connection::Open(options);
//   auto stub = connection->Stub();
//   auto context = connection->NewContext(absl::Seconds(10));
//   grpc::Status status = stub->GetRoom(context.get(), request, &reply);
//
// Security follows the server (docs/server.md): TLS unless `insecure`, roots from `tls_ca_file`
// (else the system roots), an optional client certificate for mutual TLS, and the token sent as
// `authorization: Bearer <token>` metadata on every call made with NewContext(). gRPC refuses
// call credentials on plaintext channels, so the token travels as plain metadata: with
// `insecure` only use loopback addresses.
//
// Open() does not dial (gRPC connects lazily and reconnects by itself); it fails only on options
// that cannot work: InvalidArgument for an empty address or a certificate without its key,
// NotFound / PermissionDenied for unreadable PEM or token files.
//
// Thread-safety: a Connection is immutable after Open(); share it freely (channels and stubs
// are thread-safe). Copies share the channel.
#ifndef SMOKE_CLIENT_CONNECTION_H_
#define SMOKE_CLIENT_CONNECTION_H_

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "grpcpp/grpcpp.h"
#include "smoke/v1/service.grpc.pb.h"

namespace smoke::client {

struct ConnectionOptions {
  std::string address;           // host:port of the server
  bool insecure = false;         // plaintext (the server's --insecure loopback mode)
  std::string tls_ca_file;       // PEM roots that sign the server's certificate; empty: system
  std::string tls_cert_file;     // PEM client certificate for mutual TLS (with tls_key_file)
  std::string tls_key_file;      // PEM private key of tls_cert_file
  std::string tls_server_name;   // overrides the name checked in the server's certificate
  std::string token;             // bearer token; empty: none (an insecure server's default role)
};

class Connection {
 public:
  static absl::StatusOr<Connection> Open(const ConnectionOptions& options);

  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }
  const std::string& address() const { return address_; }
  std::unique_ptr<smoke::v1::SmokeService::Stub> Stub() const;

  // A context carrying the token and, unless `deadline` is infinite, a deadline that far ahead.
  std::unique_ptr<grpc::ClientContext> NewContext(
      absl::Duration deadline = absl::InfiniteDuration()) const;
  // Adds the token to a context the caller made.
  void Authorize(grpc::ClientContext* context) const;

 private:
  Connection(std::shared_ptr<grpc::Channel> channel, std::string address, std::string token);
  std::shared_ptr<grpc::Channel> channel_;
  std::string address_;
  std::string token_;
};

// The absl::Status of a gRPC status (the codes are the same numbers); with `rpc`, the message
// reads "<rpc>: <message>".
absl::Status FromGrpcStatus(const grpc::Status& status, absl::string_view rpc = {});

// Reads a whole text file (PEM, token); NotFound or PermissionDenied name the path.
absl::StatusOr<std::string> ReadTextFile(const std::string& path);

// The token in a file: the first line that is neither empty nor a '#' comment, its first word
// (so a server token-file line "<token> <role> [name]" also works). InvalidArgument when none.
absl::StatusOr<std::string> ReadTokenFile(const std::string& path);

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_CONNECTION_H_
