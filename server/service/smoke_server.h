// SmokeServer: a running smoke-server: the SmokeService with its rooms and scheduler, the
// grpc.health.v1 health service, server reflection, keepalive, TLS or explicit insecure loopback,
// bearer-token auth and the Prometheus metrics endpoint.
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
//     and without a token file every caller is an anonymous instructor.
//
// Shutdown: health turns NOT_SERVING, new calls get UNAVAILABLE, every open stream ends with
// UNAVAILABLE, then the gRPC server shuts down with a grace period and the scheduler stops;
// with a state directory every room is saved a last time.
//
// Persistence (state_dir set, docs/server.md "Persistence"): Start brings back the rooms saved
// there before it takes calls, rooms are saved every state_save_interval and on shutdown, and a
// deleted room's file is removed (StateSaver, StateStore).
//
// Thread-safety: Shutdown may be called from any thread (a signal watcher), once or more.
#ifndef SMOKE_SERVER_SERVICE_SMOKE_SERVER_H_
#define SMOKE_SERVER_SERVICE_SMOKE_SERVER_H_

#include <memory>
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
  // The time that steps the rooms and paces the saves (RoomScheduler, Room, StateSaver);
  // borrowed, must outlive the server. Tests set a FakeClock (tests/support/fake_clock.h).
  Clock* clock = RealClock();
};

class SmokeServer {
 public:
  // Errors: InvalidArgument for options breaking the rules above, NotFound / PermissionDenied
  // for unreadable files, FailedPrecondition for a state directory that cannot be used,
  // Unavailable when the address cannot be bound.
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
