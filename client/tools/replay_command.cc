#include "client/tools/replay_command.h"

#include <algorithm>
#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/frame_recording.h"
#include "client/tools/render_frames.h"
#include "codec/frame_codec.h"

namespace smoke::client {
namespace {

std::string TableHeader(const smoke::v1::FrameMetrics& metrics) {
  std::string header = absl::StrFormat("%10s %8s %16s %10s", "time_s", "tick", "layer_height_m",
                                       "alive");
  for (const smoke::v1::ProbeReading& probe : metrics.probes()) {
    absl::StrAppendFormat(&header, " %20s", absl::StrCat(probe.name(), ".visibility_m"));
  }
  return header + "\n";
}

std::string TableRow(const codec::DecodedFrame& frame) {
  std::string row = absl::StrFormat("%10.2f %8llu %16.2f %10lld", frame.time_s,
                                    static_cast<unsigned long long>(frame.tick),
                                    frame.metrics.layer_height_m(),
                                    static_cast<long long>(frame.metrics.particles().alive()));
  for (const smoke::v1::ProbeReading& probe : frame.metrics.probes()) {
    absl::StrAppendFormat(&row, " %20.2f", probe.visibility_m());
  }
  return row + "\n";
}

}  // namespace

absl::Status RunReplay(const ReplayOptions& options, std::FILE* out) {
  absl::StatusOr<std::unique_ptr<FrameRecordingReader>> reader =
      FrameRecordingReader::Open(options.path);
  if (!reader.ok()) return reader.status();
  const smoke::v1::RoomInfo& info = (*reader)->room_info();

  std::unique_ptr<FramePngWriter> png;
  if (!options.render_dir.empty()) {
    absl::StatusOr<std::unique_ptr<FramePngWriter>> created =
        FramePngWriter::Create(options.render_settings, options.render_dir, options.camera);
    if (!created.ok()) return created.status();
    png = *std::move(created);
    if (absl::Status status = png->SetRoom(info); !status.ok()) return status;
  }

  std::fprintf(out, "recording %s: room %s (scenario %s), %.2f x %.2f x %.2f m, %llu bytes\n",
               options.path.c_str(), info.room_id().c_str(), info.scenario_name().c_str(),
               info.size_m().x(), info.size_m().y(), info.size_m().z(),
               static_cast<unsigned long long>((*reader)->file_bytes()));

  codec::FrameDecoder decoder;
  codec::DecodedFrame decoded;
  RecordedFrame recorded;
  uint64_t frames = 0;
  uint64_t decoded_frames = 0;
  uint64_t keyframes = 0;
  uint64_t undecodable = 0;
  uint64_t frame_bytes = 0;
  uint64_t rendered = 0;
  int64_t first_receive_us = 0;
  int64_t last_receive_us = 0;
  double first_time_s = 0.0;
  double last_time_s = 0.0;
  double next_row_s = 0.0;
  bool header_printed = false;
  absl::Status first_decode_error;
  while (true) {
    absl::StatusOr<bool> more = (*reader)->Next(&recorded);
    if (!more.ok()) return more.status();
    if (!*more) break;
    if (frames == 0) first_receive_us = recorded.receive_time_unix_us;
    last_receive_us = recorded.receive_time_unix_us;
    ++frames;
    frame_bytes += recorded.frame_bytes;
    if (absl::Status status = decoder.Decode(recorded.frame, &decoded); !status.ok()) {
      ++undecodable;
      if (first_decode_error.ok()) {
        first_decode_error = absl::Status(
            status.code(), absl::StrCat("frame ", recorded.index, " (tick ", recorded.frame.tick(),
                                        "): ", status.message()));
      }
      continue;
    }
    if (decoded_frames == 0) {
      first_time_s = decoded.time_s;
      next_row_s = decoded.time_s;
    }
    ++decoded_frames;
    if (decoded.keyframe) ++keyframes;
    last_time_s = decoded.time_s;
    if (decoded.time_s >= next_row_s) {
      if (!header_printed) {
        std::fputs(TableHeader(decoded.metrics).c_str(), out);
        header_printed = true;
      }
      std::fputs(TableRow(decoded).c_str(), out);
      // Rows at whole multiples of the interval after the first frame's time.
      while (next_row_s <= decoded.time_s) next_row_s += options.table_every_s;
    }
    if (png != nullptr && (decoded_frames - 1) % options.render_every == 0 &&
        (options.render_frames == 0 || rendered < options.render_frames)) {
      absl::StatusOr<std::array<float, 3>> size = RoomSizeOf(info, decoded);
      if (!size.ok()) return size.status();
      absl::StatusOr<std::string> path = png->Write(decoded, *size);
      if (!path.ok()) return path.status();
      ++rendered;
    }
  }
  const double wall_s = static_cast<double>(last_receive_us - first_receive_us) * 1e-6;
  std::fprintf(out,
               "frames %llu (%llu decoded, %llu keyframes, %llu undecodable), sim time %.2f .. "
               "%.2f s (%.2f s), received over %.2f s, %llu frame bytes, %.1f kbit/s\n",
               static_cast<unsigned long long>(frames),
               static_cast<unsigned long long>(decoded_frames),
               static_cast<unsigned long long>(keyframes),
               static_cast<unsigned long long>(undecodable), first_time_s, last_time_s,
               last_time_s - first_time_s, wall_s, static_cast<unsigned long long>(frame_bytes),
               wall_s > 0.0 ? static_cast<double>(frame_bytes) * 8.0 / 1000.0 / wall_s : 0.0);
  if (!first_decode_error.ok()) {
    std::fprintf(out, "first decode error: %s\n", first_decode_error.ToString().c_str());
  }
  if (png != nullptr) {
    std::fprintf(out, "rendered %llu frames to %s\n", static_cast<unsigned long long>(rendered),
                 options.render_dir.c_str());
  }
  return absl::OkStatus();
}

}  // namespace smoke::client
