#include "server/service/metrics_http_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <list>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"

namespace smoke::service {
namespace {

constexpr size_t kMaxRequestHeadBytes = 8192;

std::string Response(absl::string_view status, absl::string_view type, absl::string_view body) {
  return absl::StrCat("HTTP/1.0 ", status, "\r\nContent-Type: ", type,
                      "\r\nContent-Length: ", body.size(), "\r\nConnection: close\r\n\r\n", body);
}

bool HeadComplete(const std::string& request) {
  return absl::StrContains(request, "\r\n\r\n") || absl::StrContains(request, "\n\n");
}

}  // namespace

// One open client: its request head so far, then its answer being sent; closed at `deadline`.
struct MetricsHttpServer::Connection {
  int fd = -1;
  absl::Time deadline;
  std::string request;
  std::string response;  // non-empty once the head is complete
  size_t sent = 0;
};

absl::StatusOr<std::unique_ptr<MetricsHttpServer>> MetricsHttpServer::Start(
    const std::string& host, int port, const Options& options,
    std::function<std::string()> render) {
  if (options.max_connections < 1 || options.read_deadline <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "metrics: max_connections must be >= 1 and read_deadline > 0, got ",
        options.max_connections, " and ", absl::FormatDuration(options.read_deadline)));
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--metrics_address: not an IPv4 address: \"", host, "\""));
  }
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return absl::ErrnoToStatus(errno, "metrics: socket");
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 || ::listen(fd, 16) != 0) {
    const int error = errno;
    ::close(fd);
    return absl::UnavailableError(
        absl::StrCat("metrics: cannot listen on ", host, ":", port, ": ", std::strerror(error)));
  }
  socklen_t len = sizeof(addr);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  const int wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd < 0) {
    const int error = errno;
    ::close(fd);
    return absl::ErrnoToStatus(error, "metrics: eventfd");
  }
  return std::unique_ptr<MetricsHttpServer>(
      new MetricsHttpServer(fd, wake_fd, ntohs(addr.sin_port), options, std::move(render)));
}

MetricsHttpServer::MetricsHttpServer(int fd, int wake_fd, int port, const Options& options,
                                     std::function<std::string()> render)
    : fd_(fd), wake_fd_(wake_fd), port_(port), options_(options), render_(std::move(render)) {
  thread_ = std::thread([this] { Run(); });
}

MetricsHttpServer::~MetricsHttpServer() {
  const uint64_t one = 1;
  // An eventfd write of 1 cannot fail short of a counter overflow; the loop wakes at once.
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof(one));
  if (thread_.joinable()) thread_.join();
  ::close(wake_fd_);
  ::close(fd_);
}

std::string MetricsHttpServer::Answer(const std::string& request) const {
  if (!HeadComplete(request)) {
    return Response("431 Request Header Fields Too Large", "text/plain",
                    "the request head is over 8 KiB\n");
  }
  if (!absl::StartsWith(request, "GET ")) {
    return Response("405 Method Not Allowed", "text/plain", "only GET\n");
  }
  if (absl::StartsWith(request, "GET /metrics ") || absl::StartsWith(request, "GET /metrics?")) {
    return Response("200 OK", "text/plain; version=0.0.4; charset=utf-8", render_());
  }
  return Response("404 Not Found", "text/plain", "see /metrics\n");
}

void MetricsHttpServer::Run() {
  std::list<Connection> open;
  std::vector<pollfd> polled;
  std::vector<Connection*> polled_connection;  // parallel to polled[2...]
  for (;;) {
    // Close what is past its deadline, then wait for the next event or deadline.
    const absl::Time now = absl::Now();
    absl::Time next = now + absl::Seconds(1);
    for (auto it = open.begin(); it != open.end();) {
      if (it->deadline <= now) {
        ::close(it->fd);
        it = open.erase(it);
        continue;
      }
      next = std::min(next, it->deadline);
      ++it;
    }
    polled.assign({pollfd{wake_fd_, POLLIN, 0}, pollfd{fd_, POLLIN, 0}});
    polled_connection.clear();
    for (Connection& c : open) {
      polled.push_back(pollfd{c.fd, static_cast<short>(c.response.empty() ? POLLIN : POLLOUT), 0});
      polled_connection.push_back(&c);
    }
    const int timeout_ms =
        static_cast<int>(std::clamp<int64_t>(absl::ToInt64Milliseconds(next - now) + 1, 1, 1000));
    if (::poll(polled.data(), polled.size(), timeout_ms) < 0 && errno != EINTR) return;
    if (polled[0].revents != 0) break;  // the destructor
    for (size_t i = 2; i < polled.size(); ++i) {
      if (polled[i].revents == 0) continue;
      Connection& c = *polled_connection[i - 2];
      bool done = false;
      if (c.response.empty()) {
        char buf[2048];
        const ssize_t n = ::recv(c.fd, buf, sizeof(buf), 0);
        if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
        if (n <= 0) {
          done = true;  // gone before its request was complete
        } else {
          c.request.append(buf, static_cast<size_t>(n));
          if (HeadComplete(c.request) || c.request.size() >= kMaxRequestHeadBytes) {
            c.response = Answer(c.request);
            c.deadline = absl::Now() + options_.read_deadline;  // as long to take the answer
          }
        }
      }
      if (!done && !c.response.empty()) {
        const ssize_t n = ::send(c.fd, c.response.data() + c.sent, c.response.size() - c.sent,
                                 MSG_NOSIGNAL | MSG_DONTWAIT);
        if (n > 0) c.sent += static_cast<size_t>(n);
        done = (n < 0 && errno != EAGAIN && errno != EINTR) || c.sent == c.response.size();
      }
      if (done) c.deadline = absl::InfinitePast();  // closed at the top of the loop
    }
    if (polled[1].revents != 0) {
      for (;;) {
        const int client = ::accept4(fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (client < 0) break;
        if (open.size() >= static_cast<size_t>(options_.max_connections)) {
          // Full: say so without waiting for the request, and close.
          const std::string busy =
              Response("503 Service Unavailable", "text/plain", "too many connections\n");
          [[maybe_unused]] const ssize_t n =
              ::send(client, busy.data(), busy.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
          ::close(client);
          continue;
        }
        Connection c;
        c.fd = client;
        c.deadline = absl::Now() + options_.read_deadline;
        open.push_back(std::move(c));
      }
    }
  }
  for (Connection& c : open) ::close(c.fd);
}

}  // namespace smoke::service
