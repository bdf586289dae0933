// MetricsHttpServer: a minimal HTTP/1.0 endpoint for Prometheus scrapes. GET /metrics answers
// 200 with the text `render` returns (text/plain; version=0.0.4); any other path 404, any other
// method 405. One connection at a time on one thread: a scrape every few seconds is its load.
//
// Thread-safety: Start and the destructor from one thread; `render` is called on the server's
// thread and must be thread-safe.
#ifndef SMOKE_SERVER_SERVICE_METRICS_HTTP_SERVER_H_
#define SMOKE_SERVER_SERVICE_METRICS_HTTP_SERVER_H_

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/statusor.h"

namespace smoke::service {

class MetricsHttpServer {
 public:
  // Listens on `host` (an IPv4 address) and `port` (0: any free port). Errors: the socket's,
  // as Unavailable naming the address.
  static absl::StatusOr<std::unique_ptr<MetricsHttpServer>> Start(
      const std::string& host, int port, std::function<std::string()> render);
  ~MetricsHttpServer();

  int port() const { return port_; }

 private:
  MetricsHttpServer(int fd, int port, std::function<std::string()> render);
  void Run();
  void Serve(int client);

  int fd_;
  int port_;
  std::function<std::string()> render_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_METRICS_HTTP_SERVER_H_
