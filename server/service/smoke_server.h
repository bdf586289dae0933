// SmokeServer: a running smoke-server: the SmokeService with its rooms and scheduler, the
// grpc.health.v1 health service, server reflection (only when asked, or by default with
// --insecure), keepalive, TLS or explicit insecure loopback, bearer-token auth and the
// Prometheus metrics endpoint.
//
//   SmokeServerOptions options;
//   options.insecure = true;                        // loopback only, for local development
//   absl::StatusOr<std::unique_ptr<SmokeServer>> server = SmokeServer::Start(options);
//   std::cout << "listening on " << (*server)->address() << "\n";
//   (*server)->Wait();                              // until Shutdown() (e.g. on SIGTERM)
//
// Security rules (checked by Start, InvalidArgument naming the flag):
//   * without --insecure, --tls_cert_file, --tls_key_file and --token_file are required;
//   * with --insecure the listen address must be a loopback one (127.0.0.1, [::1], localhost),
//     and without a token file every caller is an anonymous instructor;
//   * the TLS private key must match the certificate (InvalidArgument naming both files, not a
//     failure to listen);
//   * the token file must not be readable or writable by others nor writable by its group, and
//     every token must be at least 16 printable characters (TokenStore::LoadFile).
//
// Shutdown: health turns NOT_SERVING, new calls get UNAVAILABLE, every open stream ends with
// UNAVAILABLE, then the gRPC server shuts down with a grace period and the scheduler stops;
// with a state directory every room is saved a last time.
//
// Persistence (state_dir set, docs/server.md "Persistence"): Start brings back the rooms saved
// there before it takes calls (and stops, Cancelled, once *stop_requested is set: a signal
// during a long restore), rooms are saved every state_save_interval and on shutdown, and a
// deleted room's file is removed (StateSaver, StateStore).
//
// Thread-safety: Shutdown may be called from any thread (a signal watcher), once or more.
#ifndef SMOKE_SERVER_SERVICE_SMOKE_SERVER_H_
#define SMOKE_SERVER_SERVICE_SMOKE_SERVER_H_

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "server/clock/clock.h"
#include "server/service/room_simulation.h"
#include "server/service/service_limits.h"

namespace grpc {
class Server;
}

namespace smoke::service {

class MetricsHttpServer;
class RoomRegistry;
class RoomScheduler;
class SmokeServiceImpl;
class StateSaver;
class StateStore;
class TokenStore;
struct ServerMetrics;

struct SmokeServerOptions {
  std::string listen_address = "127.0.0.1:50051";  // port 0: any free port
  bool insecure = false;
  std::string tls_cert_file;  // PEM certificate chain
  std::string tls_key_file;  // PEM private key
  std::string tls_client_ca_file;  // set: clients must present a certificate signed by it
  std::string token_file;
  std::string metrics_address = "127.0.0.1";
  int metrics_port = -1;  // -1: no metrics endpoint; 0: any free port
  int scheduler_threads = 2;
  RoomSimulationOptions sim;
  ServiceLimits limits;
  int keepalive_time_ms = 30'000;  // server pings an idle connection this often
  int keepalive_timeout_ms = 10'000;  // and drops it when the ping is not answered in time
  int min_client_ping_interval_ms = 10'000;  // clients may ping at most this often
  absl::Duration shutdown_grace = absl::Seconds(5);
  std::string state_dir;  // empty: rooms are not saved
  absl::Duration state_save_interval = absl::Seconds(1);
  // grpc.reflection.v1alpha.ServerReflection, which hands the whole schema to any caller.
  // Unset: on with --insecure (local development), off with TLS.
  std::optional<bool> reflection;
  // Set by a signal watcher while Start runs (borrowed; may be null): Start stops restoring
  // rooms, saves nothing and returns Cancelled.
  const std::atomic<bool>* stop_requested = nullptr;
  // The metrics endpoint's per-request read deadline and most open connections
  // (MetricsHttpServer::Options).
  absl::Duration metrics_read_deadline = absl::Seconds(2);
  int metrics_max_connections = 8;
  // The time that steps the rooms and paces the saves (RoomScheduler, Room, StateSaver);
  // borrowed, must outlive the server. Tests set a FakeClock (tests/support/fake_clock.h).
  Clock* clock = RealClock();
};

class SmokeServer {
 public:
  // Errors: InvalidArgument for options breaking the rules above, NotFound / PermissionDenied
  // for unreadable files, FailedPrecondition for a state directory that cannot be used,
  // Unavailable when the address cannot be bound, Cancelled when *stop_requested was set.
  static absl::StatusOr<std::unique_ptr<SmokeServer>> Start(const SmokeServerOptions& options);
  ~SmokeServer();

  // "host:port" actually bound.
  const std::string& address() const { return address_; }
  int port() const { return port_; }
  int metrics_port() const;  // -1 when disabled
  bool tls() const { return !options_.insecure; }

  void Shutdown();
  // Blocks until Shutdown has completed.
  void Wait();

 private:
  explicit SmokeServer(const SmokeServerOptions& options);

  SmokeServerOptions options_;
  std::string address_;
  int port_ = 0;
  std::unique_ptr<ServerMetrics> metrics_;
  std::unique_ptr<TokenStore> tokens_;
  std::unique_ptr<RoomScheduler> scheduler_;
  std::unique_ptr<RoomRegistry> rooms_;
  std::unique_ptr<StateStore> state_store_;
  std::unique_ptr<StateSaver> state_saver_;
  std::unique_ptr<SmokeServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<MetricsHttpServer> metrics_http_;
  absl::Mutex shutdown_mu_;
  bool shut_down_ ABSL_GUARDED_BY(shutdown_mu_) = false;
  absl::Notification done_;
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_SMOKE_SERVER_H_
