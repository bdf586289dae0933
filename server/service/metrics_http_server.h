// MetricsHttpServer: a minimal HTTP/1.0 endpoint for Prometheus scrapes. GET /metrics answers
// 200 with the text `render` returns (text/plain; version=0.0.4); any other path 404, any other
// method 405, a request head over 8 KiB 431.
//
// One thread runs an event loop (poll) over the listening socket and every open connection, so
// no connection waits for another: a client that sends its request a byte at a time (slowloris)
// holds only its own slot. Each connection has one deadline, `read_deadline` from its accept,
// for its whole request head (a byte now and then does not extend it), and as long again to take
// the answer; past it the connection is closed. At most `max_connections` are open: one more is
// answered 503 and closed at once. The destructor wakes the loop and returns without waiting
// for any client.
//
//   MetricsHttpServer::Options options;                 // 2 s deadline, 8 connections
//   auto http = MetricsHttpServer::Start("127.0.0.1", 9464, options, [] { return Render(); });
//
// Thread-safety: Start and the destructor from one thread; `render` is called on the server's
// thread and must be thread-safe.
#ifndef SMOKE_SERVER_SERVICE_METRICS_HTTP_SERVER_H_
#define SMOKE_SERVER_SERVICE_METRICS_HTTP_SERVER_H_

#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace smoke::service {

class MetricsHttpServer {
 public:
  struct Options {
    absl::Duration read_deadline = absl::Seconds(2);  // per connection, from its accept
    int max_connections = 8;  // open at once; >= 1
  };

  // Listens on `host` (an IPv4 address) and `port` (0: any free port). Errors: InvalidArgument
  // for a host that is not an IPv4 address or options out of range, the socket's as
  // Unavailable naming the address.
  static absl::StatusOr<std::unique_ptr<MetricsHttpServer>> Start(
      const std::string& host, int port, const Options& options,
      std::function<std::string()> render);
  static absl::StatusOr<std::unique_ptr<MetricsHttpServer>> Start(
      const std::string& host, int port, std::function<std::string()> render) {
    return Start(host, port, Options(), std::move(render));
  }
  ~MetricsHttpServer();
  MetricsHttpServer(const MetricsHttpServer&) = delete;
  MetricsHttpServer& operator=(const MetricsHttpServer&) = delete;

  int port() const { return port_; }

 private:
  struct Connection;
  MetricsHttpServer(int fd, int wake_fd, int port, const Options& options,
                    std::function<std::string()> render);
  void Run();
  // The answer to a complete request head (or to one over the size limit).
  std::string Answer(const std::string& request) const;

  const int fd_;
  const int wake_fd_;  // an eventfd: the destructor writes it to end the loop
  const int port_;
  const Options options_;
  std::function<std::string()> render_;
  std::thread thread_;
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_METRICS_HTTP_SERVER_H_
