#include "client/tools/connection_flags.h"

#include <cstdlib>
#include <string>

#include "absl/flags/flag.h"

ABSL_FLAG(std::string, server, "127.0.0.1:50051", "smoke-server address host:port");
ABSL_FLAG(bool, insecure, false,
          "Plaintext connection (the server's --insecure loopback mode); else TLS");
ABSL_FLAG(std::string, tls_ca_file, "", "PEM roots for the server certificate (default: system)");
ABSL_FLAG(std::string, tls_cert_file, "", "PEM client certificate for mutual TLS");
ABSL_FLAG(std::string, tls_key_file, "", "PEM private key of --tls_cert_file");
ABSL_FLAG(std::string, tls_server_name, "", "Name to check in the server certificate");
ABSL_FLAG(std::string, token_file, "",
          "File whose first non-comment line holds the bearer token (default: $SMOKE_TOKEN)");

namespace smoke::client {

absl::StatusOr<ConnectionOptions> ConnectionOptionsFromFlags() {
  ConnectionOptions options;
  options.address = absl::GetFlag(FLAGS_server);
  options.insecure = absl::GetFlag(FLAGS_insecure);
  options.tls_ca_file = absl::GetFlag(FLAGS_tls_ca_file);
  options.tls_cert_file = absl::GetFlag(FLAGS_tls_cert_file);
  options.tls_key_file = absl::GetFlag(FLAGS_tls_key_file);
  options.tls_server_name = absl::GetFlag(FLAGS_tls_server_name);
  const std::string token_file = absl::GetFlag(FLAGS_token_file);
  if (!token_file.empty()) {
    absl::StatusOr<std::string> token = ReadTokenFile(token_file);
    if (!token.ok()) return token.status();
    options.token = *token;
  } else if (const char* env = std::getenv("SMOKE_TOKEN"); env != nullptr) {
    options.token = env;
  }
  return options;
}

absl::StatusOr<Connection> ConnectionFromFlags() {
  absl::StatusOr<ConnectionOptions> options = ConnectionOptionsFromFlags();
  if (!options.ok()) return options.status();
  return Connection::Open(*options);
}

}  // namespace smoke::client
