// smoke-server: serves smoke.v1.SmokeService. Parses flags, starts the server, prints where it
// listens, and shuts down gracefully on SIGTERM or SIGINT. The signals are taken from the start
// of the process: one during start-up (a long restore of saved rooms) ends the start and the
// process, exit status 0. See docs/server.md.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>
#include <thread>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "server/scenario/scenario_validator.h"
#include "server/service/smoke_server.h"

ABSL_FLAG(std::string, listen, "127.0.0.1:50051", "gRPC listen address host:port (port 0: any)");
ABSL_FLAG(bool, insecure, false,
          "Plaintext on a loopback address, for local development only (no TLS)");
ABSL_FLAG(std::string, tls_cert_file, "", "PEM certificate chain of the server");
ABSL_FLAG(std::string, tls_key_file, "", "PEM private key of the server");
ABSL_FLAG(std::string, tls_client_ca_file, "",
          "PEM CA bundle; when set, clients must present a certificate it signed");
ABSL_FLAG(std::string, token_file, "",
          "Bearer tokens, one per line: \"<token> <instructor|observer> [<name>]\"");
ABSL_FLAG(std::string, metrics_address, "127.0.0.1", "IPv4 address of the metrics endpoint");
ABSL_FLAG(int, metrics_port, 9464, "Prometheus text metrics on http://ADDRESS:PORT/metrics; -1: off");
ABSL_FLAG(std::string, backend, "auto",
          "Solver for scenarios that leave settings.backend unset: auto, cpu, gpu or reference");
ABSL_FLAG(int, threads, 2, "Scheduler threads that step the rooms");
ABSL_FLAG(int, solver_threads, 1, "Worker threads per room solver (cpu backend)");
ABSL_FLAG(int, max_rooms, 64, "Most rooms on the server");
ABSL_FLAG(int64_t, max_cells_per_room, 2'000'000, "Most interior grid cells in one room");
ABSL_FLAG(int64_t, max_particles_per_room, 1'000'000, "Largest particle budget of one room");
ABSL_FLAG(int64_t, max_total_cells, 16'000'000, "Most grid cells over all rooms");
ABSL_FLAG(int64_t, max_total_particles, 32'000'000, "Largest sum of the rooms' particle budgets");
ABSL_FLAG(int, max_subscribers, 1000, "Most open Subscribe streams on the server");
ABSL_FLAG(int, max_subscribers_per_room, 500, "Most open Subscribe streams on one room");
ABSL_FLAG(double, max_time_scale, 100.0, "Largest time scale a room may run at");
ABSL_FLAG(int, queue_frames, 8, "Latest-wins queue depth per subscriber, frames");
ABSL_FLAG(int, keepalive_time_ms, 30000, "Keepalive ping interval on idle connections, ms");
ABSL_FLAG(int, keepalive_timeout_ms, 10000, "Keepalive ping timeout, ms");
ABSL_FLAG(double, shutdown_grace_s, 5.0, "Seconds calls get to finish on shutdown");
ABSL_FLAG(std::string, state_dir, "",
          "Directory where rooms are saved (one file each) and restored from at start-up; "
          "empty: rooms are not saved");
ABSL_FLAG(double, state_save_interval_s, 1.0,
          "Wall seconds between two saves of every room (with --state_dir; also on shutdown)");
ABSL_FLAG(std::optional<bool>, reflection, std::nullopt,
          "--reflection=true or =false: serve grpc.reflection (the whole schema, to any caller); "
          "unset: on with --insecure, off with TLS");
ABSL_FLAG(int, max_request_bytes, 4 << 20,
          "Largest request message in bytes (raise it for meshes sent in CreateRoom)");
ABSL_FLAG(int, max_fires_per_room, smoke::scenario::ScenarioLimits::kDefaultMaxFires,
          "Most fires in one room's scenario");
ABSL_FLAG(int, max_events_per_room, smoke::scenario::ScenarioLimits::kDefaultMaxEvents,
          "Most events in one room's scenario");
ABSL_FLAG(int, max_probes_per_room, smoke::scenario::ScenarioLimits::kDefaultMaxProbes,
          "Most probes in one room's scenario (each is in every GetRoomStatus)");
ABSL_FLAG(int, max_openings_per_room, smoke::scenario::ScenarioLimits::kDefaultMaxOpenings,
          "Most openings in one room");
ABSL_FLAG(int, max_obstacles_per_room, smoke::scenario::ScenarioLimits::kDefaultMaxObstacles,
          "Most obstacle boxes in one room (a mesh's included)");
ABSL_FLAG(double, metrics_read_deadline_s, 2.0,
          "Seconds a metrics client gets to send its request (and again to take the answer)");
ABSL_FLAG(int, metrics_max_connections, 8, "Most open connections to the metrics endpoint");

namespace {

absl::StatusOr<smoke::v1::Backend> ParseBackend(const std::string& name) {
  if (name == "auto") return smoke::v1::BACKEND_AUTO;
  if (name == "cpu") return smoke::v1::BACKEND_CPU;
  if (name == "gpu") return smoke::v1::BACKEND_GPU;
  if (name == "reference") return smoke::v1::BACKEND_REFERENCE;
  return absl::InvalidArgumentError(
      absl::StrCat("--backend must be auto, cpu, gpu or reference, got \"", name, "\""));
}

}  // namespace

int main(int argc, char** argv) {
  absl::FlagsUsageConfig usage_config;
  // --help lists this file's flags (absl's default matches the file name to the program's).
  usage_config.contains_helpshort_flags = [](absl::string_view file) {
    return absl::StrContains(file, "smoke_server_main");
  };
  usage_config.contains_help_flags = usage_config.contains_helpshort_flags;
  absl::SetFlagsUsageConfig(usage_config);
  absl::SetProgramUsageMessage(
      "serves the smoke simulation service (smoke.v1.SmokeService). Examples:\n"
      "  smoke-server --insecure                       # loopback development server\n"
      "  smoke-server --listen 0.0.0.0:50051 --tls_cert_file cert.pem --tls_key_file key.pem \\\n"
      "               --token_file tokens.txt");
  // Signals are taken by one watcher thread, started before anything else; every other thread
  // blocks them. Until the server runs, a signal only sets `stop_requested` (Start looks at it
  // between saved rooms); afterwards it shuts the server down.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::atomic<bool> stop_requested{false};
  absl::Mutex server_mu;
  smoke::service::SmokeServer* running = nullptr;  // guarded by server_mu
  std::thread watcher([&] {
    int signal = 0;
    sigwait(&signals, &signal);
    absl::MutexLock lock(&server_mu);
    stop_requested.store(true);
    if (running != nullptr) running->Shutdown();
  });
  struct JoinWatcher {  // every way out of main: wake the watcher if it still waits, join it
    std::thread& watcher;
    std::atomic<bool>& stop_requested;
    ~JoinWatcher() {
      if (!stop_requested.load()) kill(getpid(), SIGTERM);
      watcher.join();
    }
  } join_watcher{watcher, stop_requested};

  absl::ParseCommandLine(argc, argv);

  absl::StatusOr<smoke::v1::Backend> backend = ParseBackend(absl::GetFlag(FLAGS_backend));
  if (!backend.ok()) {
    std::cerr << "smoke-server: " << backend.status().message() << "\n";
    return 2;
  }
  smoke::service::SmokeServerOptions options;
  options.listen_address = absl::GetFlag(FLAGS_listen);
  options.insecure = absl::GetFlag(FLAGS_insecure);
  options.tls_cert_file = absl::GetFlag(FLAGS_tls_cert_file);
  options.tls_key_file = absl::GetFlag(FLAGS_tls_key_file);
  options.tls_client_ca_file = absl::GetFlag(FLAGS_tls_client_ca_file);
  options.token_file = absl::GetFlag(FLAGS_token_file);
  options.metrics_address = absl::GetFlag(FLAGS_metrics_address);
  options.metrics_port = absl::GetFlag(FLAGS_metrics_port);
  options.scheduler_threads = absl::GetFlag(FLAGS_threads);
  options.sim.default_backend = *backend;
  options.sim.solver_threads = absl::GetFlag(FLAGS_solver_threads);
  options.limits.max_rooms = absl::GetFlag(FLAGS_max_rooms);
  options.limits.max_cells_per_room = absl::GetFlag(FLAGS_max_cells_per_room);
  options.limits.max_particles_per_room = absl::GetFlag(FLAGS_max_particles_per_room);
  options.limits.max_total_cells = absl::GetFlag(FLAGS_max_total_cells);
  options.limits.max_total_particles = absl::GetFlag(FLAGS_max_total_particles);
  options.limits.max_subscribers = absl::GetFlag(FLAGS_max_subscribers);
  options.limits.max_subscribers_per_room = absl::GetFlag(FLAGS_max_subscribers_per_room);
  options.limits.max_time_scale = absl::GetFlag(FLAGS_max_time_scale);
  options.limits.subscriber_queue_frames = absl::GetFlag(FLAGS_queue_frames);
  options.keepalive_time_ms = absl::GetFlag(FLAGS_keepalive_time_ms);
  options.keepalive_timeout_ms = absl::GetFlag(FLAGS_keepalive_timeout_ms);
  options.shutdown_grace = absl::Seconds(absl::GetFlag(FLAGS_shutdown_grace_s));
  options.state_dir = absl::GetFlag(FLAGS_state_dir);
  options.state_save_interval = absl::Seconds(absl::GetFlag(FLAGS_state_save_interval_s));
  options.reflection = absl::GetFlag(FLAGS_reflection);
  options.limits.max_request_bytes = absl::GetFlag(FLAGS_max_request_bytes);
  options.limits.max_fires_per_room = absl::GetFlag(FLAGS_max_fires_per_room);
  options.limits.max_events_per_room = absl::GetFlag(FLAGS_max_events_per_room);
  options.limits.max_probes_per_room = absl::GetFlag(FLAGS_max_probes_per_room);
  options.limits.max_openings_per_room = absl::GetFlag(FLAGS_max_openings_per_room);
  options.limits.max_obstacles_per_room = absl::GetFlag(FLAGS_max_obstacles_per_room);
  options.metrics_read_deadline = absl::Seconds(absl::GetFlag(FLAGS_metrics_read_deadline_s));
  options.metrics_max_connections = absl::GetFlag(FLAGS_metrics_max_connections);
  options.stop_requested = &stop_requested;

  absl::StatusOr<std::unique_ptr<smoke::service::SmokeServer>> server =
      smoke::service::SmokeServer::Start(options);
  if (!server.ok()) {
    if (absl::IsCancelled(server.status()) && stop_requested.load()) {
      std::cerr << "smoke-server: " << server.status().message() << "\n";
      return 0;  // a signal during start-up: a clean stop
    }
    std::cerr << "smoke-server: " << server.status().message() << "\n";
    return 2;
  }
  // What the start line prints is read under server_mu, before the watcher may shut the server
  // down (Shutdown stops the metrics endpoint).
  std::string address;
  int metrics_port = -1;
  {
    absl::MutexLock lock(&server_mu);
    running = server->get();
    address = running->address();
    metrics_port = running->metrics_port();
    // A signal after the restore but before this point: shut down now.
    if (stop_requested.load()) running->Shutdown();
  }
  std::printf("smoke-server listening on %s%s\n", address.c_str(),
              metrics_port >= 0 ? absl::StrCat(", metrics on http://", options.metrics_address,
                                               ":", metrics_port, "/metrics")
                                      .c_str()
                                : "");
  std::fflush(stdout);

  (*server)->Wait();
  {
    absl::MutexLock lock(&server_mu);
    running = nullptr;
  }
  return 0;  // join_watcher wakes the watcher when no signal came, and joins it
}
