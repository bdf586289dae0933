#include "server/service/server_metrics.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace smoke::service {

void LatencyHistogram::Observe(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) seconds = 0.0;
  size_t bucket = 0;
  while (bucket < kBoundsS.size() && seconds > kBoundsS[bucket]) ++bucket;
  buckets_[bucket].fetch_add(1, std::memory_order_relaxed);
  count_.fetch_add(1, std::memory_order_relaxed);
  sum_ns_.fetch_add(static_cast<uint64_t>(seconds * 1e9), std::memory_order_relaxed);
}

void LatencyHistogram::Render(absl::string_view name, absl::string_view help,
                              std::string* out) const {
  absl::StrAppend(out, "# HELP ", name, " ", help, "\n# TYPE ", name, " histogram\n");
  uint64_t cumulative = 0;
  for (size_t i = 0; i < buckets_.size(); ++i) {
    cumulative += buckets_[i].load(std::memory_order_relaxed);
    const std::string le = i < kBoundsS.size() ? absl::StrFormat("%g", kBoundsS[i]) : "+Inf";
    absl::StrAppend(out, name, "_bucket{le=\"", le, "\"} ", cumulative, "\n");
  }
  absl::StrAppend(out, name, "_sum ",
                  absl::StrFormat("%.9f", static_cast<double>(sum_ns_.load()) * 1e-9), "\n");
  absl::StrAppend(out, name, "_count ", count_.load(std::memory_order_relaxed), "\n");
}

namespace {

void Metric(std::string* out, absl::string_view name, absl::string_view type,
            absl::string_view help, int64_t value) {
  absl::StrAppend(out, "# HELP ", name, " ", help, "\n# TYPE ", name, " ", type, "\n", name, " ",
                  value, "\n");
}

}  // namespace

std::string ServerMetrics::RenderPrometheus(int64_t rooms, int64_t paused_rooms) const {
  std::string out;
  auto load = [](const std::atomic<uint64_t>& v) {
    return static_cast<int64_t>(v.load(std::memory_order_relaxed));
  };
  Metric(&out, "smoke_rooms", "gauge", "Rooms on the server.", rooms);
  Metric(&out, "smoke_rooms_paused", "gauge", "Rooms that are paused.", paused_rooms);
  Metric(&out, "smoke_subscribers", "gauge", "Open Subscribe streams.", subscribers.load());
  Metric(&out, "smoke_frames_encoded_total", "counter",
         "Frames encoded (once per room, tick and distinct setting).", load(frames_encoded));
  Metric(&out, "smoke_frames_sent_total", "counter", "Frames written to subscribers.",
         load(frames_sent));
  Metric(&out, "smoke_frames_dropped_total", "counter",
         "Frames dropped by full subscriber queues (slow clients).", load(frames_dropped));
  Metric(&out, "smoke_bytes_sent_total", "counter", "Frame bytes written to subscribers.",
         load(bytes_sent));
  Metric(&out, "smoke_steps_total", "counter", "Simulation steps over all rooms.", load(steps));
  Metric(&out, "smoke_rpcs_total", "counter", "RPCs handled.", load(rpcs));
  Metric(&out, "smoke_rpc_errors_total", "counter", "RPCs that ended with an error status.",
         load(rpc_errors));
  step_seconds.Render("smoke_step_seconds", "Wall time of one simulation step.", &out);
  encode_seconds.Render("smoke_encode_seconds", "Wall time of encoding one frame.", &out);
  return out;
}

}  // namespace smoke::service
