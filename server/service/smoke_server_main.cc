// smoke-server: serves smoke.v1.SmokeService. Parses flags, starts the server, prints where it
// listens, and shuts down gracefully on SIGTERM or SIGINT. See docs/server.md.
#include <signal.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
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
  absl::ParseCommandLine(argc, argv);

  // Signals are taken by one watcher thread; every other thread blocks them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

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

  absl::StatusOr<std::unique_ptr<smoke::service::SmokeServer>> server =
      smoke::service::SmokeServer::Start(options);
  if (!server.ok()) {
    std::cerr << "smoke-server: " << server.status().message() << "\n";
    return 2;
  }
  std::printf("smoke-server listening on %s%s\n", (*server)->address().c_str(),
              (*server)->metrics_port() >= 0
                  ? absl::StrCat(", metrics on http://", options.metrics_address, ":",
                                 (*server)->metrics_port(), "/metrics")
                        .c_str()
                  : "");
  std::fflush(stdout);

  std::thread watcher([&signals, s = server->get()] {
    int signal = 0;
    sigwait(&signals, &signal);
    s->Shutdown();
  });
  (*server)->Wait();
  // Shut down by a signal: the watcher has returned. Otherwise it still waits: wake it.
  kill(getpid(), SIGTERM);
  watcher.join();
  return 0;
}
