#include "server/service/smoke_server.h"

#include <openssl/bio.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/grpcpp.h"
#include "grpcpp/health_check_service_interface.h"
#include "grpcpp/impl/server_builder_option.h"
#include "grpcpp/impl/server_builder_plugin.h"
#include "grpcpp/security/server_credentials.h"
#include "server/service/metrics_http_server.h"
#include "server/service/room_registry.h"
#include "server/service/room_scheduler.h"
#include "server/service/server_metrics.h"
#include "server/service/service_log.h"
#include "server/service/smoke_service.h"
#include "server/service/state_saver.h"
#include "server/service/state_store.h"
#include "server/service/token_store.h"

namespace smoke::service {
namespace {

absl::StatusOr<std::string> ReadFile(absl::string_view flag, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("--", flag, ": cannot read \"", path, "\""));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// OpenSSL objects, freed on every path out.
struct BioFree {
  void operator()(BIO* bio) const { BIO_free(bio); }
};
struct X509Free {
  void operator()(X509* x509) const { X509_free(x509); }
};
struct KeyFree {
  void operator()(EVP_PKEY* key) const { EVP_PKEY_free(key); }
};

std::unique_ptr<BIO, BioFree> PemBio(const std::string& pem) {
  return std::unique_ptr<BIO, BioFree>(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
}

// gRPC reports a key that does not fit its certificate only as a port it cannot listen on;
// checked here first, each file named. (The first certificate of the chain is the server's.)
absl::Status CheckKeyPair(const SmokeServerOptions& options, const std::string& cert_pem,
                          const std::string& key_pem) {
  auto cert_bio = PemBio(cert_pem);
  std::unique_ptr<X509, X509Free> cert(
      cert_bio ? PEM_read_bio_X509(cert_bio.get(), nullptr, nullptr, nullptr) : nullptr);
  if (cert == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat("--tls_cert_file: \"", options.tls_cert_file,
                                                   "\" holds no PEM certificate"));
  }
  auto key_bio = PemBio(key_pem);
  std::unique_ptr<EVP_PKEY, KeyFree> key(
      key_bio ? PEM_read_bio_PrivateKey(key_bio.get(), nullptr, nullptr, nullptr) : nullptr);
  if (key == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--tls_key_file: \"", options.tls_key_file,
        "\" holds no PEM private key (or an encrypted one, which the server cannot read)"));
  }
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--tls_key_file: the private key in \"", options.tls_key_file,
        "\" does not match the certificate in \"", options.tls_cert_file, "\""));
  }
  return absl::OkStatus();
}

// Server reflection on or off for one server. Linking grpc++_reflection registers its plugin
// for every ServerBuilder of the process (a static initialiser), so the option removes it, or
// adds it when asked.
class ReflectionOption final : public grpc::ServerBuilderOption {
 public:
  explicit ReflectionOption(bool on) : on_(on) {}
  void UpdateArguments(grpc::ChannelArguments*) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override {
    auto reflection = std::make_unique<grpc::reflection::ProtoServerReflectionPlugin>();
    const std::string name = reflection->name();
    plugins->erase(std::remove_if(plugins->begin(), plugins->end(),
                                  [&name](const auto& plugin) { return plugin->name() == name; }),
                   plugins->end());
    if (on_) plugins->push_back(std::move(reflection));
  }

 private:
  const bool on_;
};

bool StopRequested(const SmokeServerOptions& options) {
  return options.stop_requested != nullptr && options.stop_requested->load();
}

bool IsLoopback(absl::string_view address) {
  return absl::StartsWith(address, "127.") || absl::StartsWith(address, "[::1]:") ||
         absl::StartsWith(address, "localhost:");
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> Credentials(
    const SmokeServerOptions& options) {
  if (options.insecure) return grpc::InsecureServerCredentials();
  absl::StatusOr<std::string> cert = ReadFile("tls_cert_file", options.tls_cert_file);
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key = ReadFile("tls_key_file", options.tls_key_file);
  if (!key.ok()) return key.status();
  if (absl::Status s = CheckKeyPair(options, *cert, *key); !s.ok()) return s;
  grpc::SslServerCredentialsOptions ssl;
  ssl.pem_key_cert_pairs.push_back({*key, *cert});
  if (!options.tls_client_ca_file.empty()) {
    absl::StatusOr<std::string> ca = ReadFile("tls_client_ca_file", options.tls_client_ca_file);
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = *ca;
    ssl.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(ssl);
}

}  // namespace

SmokeServer::SmokeServer(const SmokeServerOptions& options) : options_(options) {}

absl::StatusOr<std::unique_ptr<SmokeServer>> SmokeServer::Start(
    const SmokeServerOptions& options) {
  if (options.insecure) {
    if (!IsLoopback(options.listen_address)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--listen: with --insecure the address must be loopback (127.0.0.1:PORT), got \"",
          options.listen_address, "\""));
    }
  } else {
    if (options.tls_cert_file.empty() || options.tls_key_file.empty()) {
      return absl::InvalidArgumentError(
          "--tls_cert_file and --tls_key_file are required (or --insecure for loopback "
          "development)");
    }
    if (options.token_file.empty()) {
      return absl::InvalidArgumentError(
          "--token_file is required with TLS (or --insecure for loopback development)");
    }
  }
  if (options.scheduler_threads < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--threads must be >= 1, got ", options.scheduler_threads));
  }
  std::unique_ptr<SmokeServer> server(new SmokeServer(options));
  if (options.token_file.empty()) {
    server->tokens_ = std::make_unique<TokenStore>(TokenStore::AllowAll());
  } else {
    absl::StatusOr<TokenStore> tokens = TokenStore::LoadFile(options.token_file);
    if (!tokens.ok()) return tokens.status();
    server->tokens_ = std::make_unique<TokenStore>(*std::move(tokens));
  }
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials = Credentials(options);
  if (!credentials.ok()) return credentials.status();

  server->metrics_ = std::make_unique<ServerMetrics>();
  server->scheduler_ = std::make_unique<RoomScheduler>(options.scheduler_threads, options.clock);
  server->rooms_ = std::make_unique<RoomRegistry>(options.limits, options.sim,
                                                  server->scheduler_.get(), server->metrics_.get());
  if (!options.state_dir.empty()) {
    if (options.state_save_interval <= absl::ZeroDuration()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--state_save_interval_s must be > 0, got ",
                       absl::ToDoubleSeconds(options.state_save_interval)));
    }
    absl::StatusOr<std::unique_ptr<StateStore>> store = StateStore::Open(options.state_dir);
    if (!store.ok()) return store.status();
    server->state_store_ = *std::move(store);
    server->state_saver_ = std::make_unique<StateSaver>(
        server->state_store_.get(), server->rooms_.get(), options.state_save_interval,
        options.clock);
    StateSaver* saver = server->state_saver_.get();
    server->rooms_->SetOnDelete([saver](const std::string& id) { saver->Forget(id); });
    const StateSaver::RestoreResult restored = saver->RestoreAll(options.stop_requested);
    if (StopRequested(options)) {
      // A signal during the restore: nothing was served, so nothing is saved (the files are as
      // they were, less any moved aside).
      LogEvent(absl::StrCat("state: stopped by a signal after restoring ", restored.restored,
                            " rooms"));
      server->state_saver_.reset();
      server->scheduler_->Stop();
      return absl::CancelledError("stopped by a signal while restoring rooms");
    }
    LogEvent(absl::StrCat("state: ", restored.restored, " rooms restored, ", restored.skipped,
                          " skipped, from \"", options.state_dir, "\"; saving every ",
                          absl::FormatDuration(options.state_save_interval)));
    saver->Start();
  }
  server->service_ = std::make_unique<SmokeServiceImpl>(
      server->rooms_.get(), server->tokens_.get(), server->metrics_.get(), options.clock);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder builder;
  builder.SetOption(
      std::make_unique<ReflectionOption>(options.reflection.value_or(options.insecure)));
  builder.SetMaxReceiveMessageSize(options.limits.max_request_bytes);
  builder.AddListeningPort(options.listen_address, *credentials, &server->port_);
  builder.RegisterService(server->service_.get());
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, options.keepalive_time_ms);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, options.keepalive_timeout_ms);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
                             options.min_client_ping_interval_ms);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PING_STRIKES, 2);
  server->server_ = builder.BuildAndStart();
  if (server->server_ == nullptr || server->port_ == 0) {
    return absl::UnavailableError(
        absl::StrCat("--listen: cannot listen on \"", options.listen_address, "\""));
  }
  const std::string host =
      options.listen_address.substr(0, options.listen_address.rfind(':'));
  server->address_ = absl::StrCat(host, ":", server->port_);
  grpc::HealthCheckServiceInterface* health = server->server_->GetHealthCheckService();
  if (health != nullptr) {
    health->SetServingStatus(true);
    health->SetServingStatus("smoke.v1.SmokeService", true);
  }
  if (options.metrics_port >= 0) {
    ServerMetrics* metrics = server->metrics_.get();
    RoomRegistry* rooms = server->rooms_.get();
    MetricsHttpServer::Options http_options;
    http_options.read_deadline = options.metrics_read_deadline;
    http_options.max_connections = options.metrics_max_connections;
    absl::StatusOr<std::unique_ptr<MetricsHttpServer>> http = MetricsHttpServer::Start(
        options.metrics_address, options.metrics_port, http_options, [metrics, rooms] {
          int64_t paused = 0;
          const auto list = rooms->List();
          for (const auto& room : list) paused += room->paused() ? 1 : 0;
          return metrics->RenderPrometheus(static_cast<int64_t>(list.size()), paused);
        });
    if (!http.ok()) {
      server->Shutdown();
      return http.status();
    }
    server->metrics_http_ = *std::move(http);
  }
  LogEvent(absl::StrCat("listening on ", server->address_,
                        options.insecure ? " (insecure, loopback only)" : " (TLS)",
                        options.reflection.value_or(options.insecure) ? ", reflection on" : "",
                        options.tls_client_ca_file.empty() ? "" : ", client certificates required",
                        server->tokens_->allow_all()
                            ? ", no token file: every caller is an instructor"
                            : absl::StrCat(", ", server->tokens_->size(), " tokens"),
                        server->metrics_http_ != nullptr
                            ? absl::StrCat(", metrics on http://", options.metrics_address, ":",
                                           server->metrics_http_->port(), "/metrics")
                            : ""));
  return server;
}

int SmokeServer::metrics_port() const {
  return metrics_http_ != nullptr ? metrics_http_->port() : -1;
}

void SmokeServer::Shutdown() {
  {
    absl::MutexLock lock(&shutdown_mu_);
    if (shut_down_) return;
    shut_down_ = true;
  }
  LogEvent("shutting down");
  if (server_ != nullptr) {
    if (grpc::HealthCheckServiceInterface* health = server_->GetHealthCheckService()) {
      health->Shutdown();  // every service NOT_SERVING from now on
    }
  }
  if (service_ != nullptr) service_->BeginShutdown();  // streams end with UNAVAILABLE
  if (server_ != nullptr) {
    server_->Shutdown(std::chrono::system_clock::now() +
                      absl::ToChronoMilliseconds(options_.shutdown_grace));
  }
  if (scheduler_ != nullptr) scheduler_->Stop();
  if (state_saver_ != nullptr) {
    state_saver_->Stop();
    const absl::Time start = absl::Now();
    const absl::Status saved = state_saver_->SaveAll();
    LogEvent(absl::StrCat("state: saved ", rooms_->size(), " rooms in ",
                          absl::FormatDuration(absl::Now() - start),
                          saved.ok() ? "" : absl::StrCat(" (", saved.ToString(), ")"), "; ",
                          state_saver_->Summary()));
  }
  metrics_http_.reset();
  LogEvent("stopped");
  done_.Notify();
}

void SmokeServer::Wait() { done_.WaitForNotification(); }

SmokeServer::~SmokeServer() {
  Shutdown();
  if (server_ != nullptr) server_->Wait();
}

}  // namespace smoke::service
