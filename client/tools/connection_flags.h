// The connection flags every client tool shares (smoke-client, smoke-scenario):
//   --server host:port, --insecure, --tls_ca_file, --tls_cert_file, --tls_key_file,
//   --tls_server_name, --token_file (or the SMOKE_TOKEN environment variable).
// Linking this library defines the flags; ConnectionFromFlags() reads them after
// absl::ParseCommandLine. Errors as Connection::Open and ReadTokenFile (connection.h).
#ifndef SMOKE_CLIENT_TOOLS_CONNECTION_FLAGS_H_
#define SMOKE_CLIENT_TOOLS_CONNECTION_FLAGS_H_

#include "absl/status/statusor.h"
#include "client/connection.h"

namespace smoke::client {

absl::StatusOr<ConnectionOptions> ConnectionOptionsFromFlags();
absl::StatusOr<Connection> ConnectionFromFlags();

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_TOOLS_CONNECTION_FLAGS_H_
