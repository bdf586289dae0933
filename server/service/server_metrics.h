// ServerMetrics: the server's counters and histograms, rendered as Prometheus text (version
// 0.0.4) for the metrics HTTP endpoint.
//
//   metrics.frames_sent.fetch_add(1, std::memory_order_relaxed);
//   metrics.step_seconds.Observe(0.004);
//   std::string text = metrics.RenderPrometheus(rooms_now);
//
// Thread-safety: every member is updated with atomics; any thread may update and render.
#ifndef SMOKE_SERVER_SERVICE_SERVER_METRICS_H_
#define SMOKE_SERVER_SERVICE_SERVER_METRICS_H_

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "absl/strings/string_view.h"

namespace smoke::service {

// Fixed buckets from 0.1 ms to 1 s, in seconds.
class LatencyHistogram {
 public:
  static constexpr std::array<double, 10> kBoundsS = {0.0001, 0.0005, 0.001, 0.0025, 0.005,
                                                      0.01,   0.025,  0.05,  0.1,    1.0};
  void Observe(double seconds);
  void Render(absl::string_view name, absl::string_view help, std::string* out) const;

 private:
  std::array<std::atomic<uint64_t>, kBoundsS.size() + 1> buckets_{};  // last: +Inf
  std::atomic<uint64_t> count_{0};
  std::atomic<uint64_t> sum_ns_{0};
};

struct ServerMetrics {
  std::atomic<int64_t> subscribers{0};
  std::atomic<uint64_t> frames_encoded{0};  // once per distinct setting
  std::atomic<uint64_t> frames_sent{0};  // per subscriber
  std::atomic<uint64_t> frames_dropped{0};  // per subscriber, by full latest-wins queues
  std::atomic<uint64_t> bytes_sent{0};
  std::atomic<uint64_t> steps{0};
  std::atomic<uint64_t> rpcs{0};
  std::atomic<uint64_t> rpc_errors{0};
  LatencyHistogram step_seconds;
  LatencyHistogram encode_seconds;

  std::string RenderPrometheus(int64_t rooms, int64_t paused_rooms) const;
};

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_SERVER_METRICS_H_
