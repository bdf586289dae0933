#include "client/tools/subscribe_flags.h"

#include <cmath>
#include <cstdint>

#include "absl/flags/flag.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

ABSL_FLAG(std::string, channels, "",
          "Comma list of grid, particles, metrics, soot, temperature (default: the subcommand's)");
ABSL_FLAG(double, rate_hz, 10.0, "Frames per simulated second, [0.01, 100]");
ABSL_FLAG(int32_t, lod, 0, "Grid level of detail: 0 full, 1 2x, 2 4x downsampled");
ABSL_FLAG(std::string, roi, "",
          "Grid region of interest in metres, \"xmin,ymin,zmin,xmax,ymax,zmax\" (default: the "
          "whole room)");
ABSL_FLAG(int32_t, particle_budget, 0, "Most particles per batch; 0: the server's 10,000");
ABSL_FLAG(int32_t, position_bits, 0, "Particle position bits per axis, [4, 20]; 0: the server's 10");
ABSL_FLAG(double, max_position_error_m, 0.0,
          "Largest particle position error per axis, metres, [0.0005, 1]; 0: --position_bits");
ABSL_FLAG(int32_t, heat_bits, 0, "Particle heat bits, [1, 8]; 0: the server's 8");
ABSL_FLAG(int32_t, max_kbit_per_s, 0,
          "Bandwidth budget, kbit/s; the server fits the stream to it; 0: the server's 1000");
ABSL_FLAG(int32_t, reconnect_initial_ms, 250, "First wait before reconnecting, ms");
ABSL_FLAG(int32_t, reconnect_max_ms, 10000, "Longest wait between reconnection attempts, ms");
ABSL_FLAG(int32_t, reconnect_max_attempts, 0,
          "Consecutive failed attempts before giving up; 0: never");

namespace smoke::client {

const std::vector<std::string>& SubscribeFlagNames() {
  static const std::vector<std::string>* const names = new std::vector<std::string>{
      "channels",        "rate_hz",           "lod",           "roi",
      "particle_budget", "position_bits",     "max_position_error_m",
      "heat_bits",       "max_kbit_per_s",    "reconnect_initial_ms",
      "reconnect_max_ms", "reconnect_max_attempts"};
  return *names;
}

absl::StatusOr<std::vector<smoke::v1::Channel>> ParseChannels(const std::string& text) {
  std::vector<smoke::v1::Channel> channels;
  for (absl::string_view name : absl::StrSplit(text, ',', absl::SkipWhitespace())) {
    name = absl::StripAsciiWhitespace(name);
    smoke::v1::Channel channel;
    if (name == "grid") {
      channel = smoke::v1::CHANNEL_GRID;
    } else if (name == "particles") {
      channel = smoke::v1::CHANNEL_PARTICLES;
    } else if (name == "metrics") {
      channel = smoke::v1::CHANNEL_METRICS;
    } else if (name == "soot") {
      channel = smoke::v1::CHANNEL_SOOT;
    } else if (name == "temperature") {
      channel = smoke::v1::CHANNEL_TEMPERATURE;
    } else {
      return absl::InvalidArgumentError(absl::StrCat(
          "--channels: unknown channel \"", name,
          "\" (want grid, particles, metrics, soot, temperature)"));
    }
    for (smoke::v1::Channel seen : channels) {
      if (seen == channel) {
        return absl::InvalidArgumentError(absl::StrCat("--channels: \"", name, "\" repeated"));
      }
    }
    channels.push_back(channel);
  }
  if (channels.empty()) return absl::InvalidArgumentError("--channels: no channel given");
  return channels;
}

namespace {

absl::Status ParseRoi(const std::string& text, smoke::v1::Box* box) {
  std::vector<std::string> parts = absl::StrSplit(text, ',');
  double v[6];
  if (parts.size() != 6) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--roi: want 6 numbers \"xmin,ymin,zmin,xmax,ymax,zmax\", got ", parts.size()));
  }
  for (int i = 0; i < 6; ++i) {
    if (!absl::SimpleAtod(absl::StripAsciiWhitespace(parts[static_cast<size_t>(i)]), &v[i]) ||
        !std::isfinite(v[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("--roi: \"", parts[static_cast<size_t>(i)], "\" is not a finite number"));
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (!(v[axis] < v[axis + 3])) {
      return absl::InvalidArgumentError(absl::StrCat("--roi: min must be below max on axis ",
                                                     std::string(1, "xyz"[axis]), ", got ", v[axis], " and ",
                                                     v[axis + 3]));
    }
  }
  box->mutable_min_m()->set_x(v[0]);
  box->mutable_min_m()->set_y(v[1]);
  box->mutable_min_m()->set_z(v[2]);
  box->mutable_max_m()->set_x(v[3]);
  box->mutable_max_m()->set_y(v[4]);
  box->mutable_max_m()->set_z(v[5]);
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<smoke::v1::SubscribeRequest> SubscribeRequestFromFlags(
    const std::string& room_id, const std::vector<smoke::v1::Channel>& default_channels) {
  smoke::v1::SubscribeRequest request;
  request.set_room_id(room_id);
  std::vector<smoke::v1::Channel> channels = default_channels;
  if (const std::string text = absl::GetFlag(FLAGS_channels); !text.empty()) {
    absl::StatusOr<std::vector<smoke::v1::Channel>> parsed = ParseChannels(text);
    if (!parsed.ok()) return parsed.status();
    channels = *parsed;
  }
  for (smoke::v1::Channel channel : channels) request.add_channels(channel);

  const double rate_hz = absl::GetFlag(FLAGS_rate_hz);
  if (!(rate_hz >= 0.01 && rate_hz <= 100.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--rate_hz: must be in [0.01, 100], got ", rate_hz));
  }
  request.set_rate_hz(rate_hz);
  const int lod = absl::GetFlag(FLAGS_lod);
  if (lod < 0 || lod > 2) {
    return absl::InvalidArgumentError(absl::StrCat("--lod: must be 0, 1 or 2, got ", lod));
  }
  request.set_lod(static_cast<uint32_t>(lod));
  if (const std::string roi = absl::GetFlag(FLAGS_roi); !roi.empty()) {
    if (absl::Status status = ParseRoi(roi, request.mutable_region_of_interest()); !status.ok()) {
      return status;
    }
  }
  const int budget = absl::GetFlag(FLAGS_particle_budget);
  if (budget < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--particle_budget: must be >= 1 (0: the server's default), got ", budget));
  }
  if (budget > 0) request.set_particle_budget(static_cast<uint32_t>(budget));
  const int bits = absl::GetFlag(FLAGS_position_bits);
  if (bits != 0 && (bits < 4 || bits > 20)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--position_bits: must be in [4, 20] (0: the server's default), got ", bits));
  }
  if (bits > 0) request.set_position_bits(static_cast<uint32_t>(bits));
  const double max_error_m = absl::GetFlag(FLAGS_max_position_error_m);
  if (max_error_m != 0.0 && !(max_error_m >= 0.0005 && max_error_m <= 1.0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--max_position_error_m: must be in [0.0005, 1] (0: unset), got ", max_error_m));
  }
  if (max_error_m > 0.0) request.set_max_position_error_m(max_error_m);
  const int heat_bits = absl::GetFlag(FLAGS_heat_bits);
  if (heat_bits != 0 && (heat_bits < 1 || heat_bits > 8)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--heat_bits: must be in [1, 8] (0: the server's default), got ", heat_bits));
  }
  if (heat_bits > 0) request.set_heat_bits(static_cast<uint32_t>(heat_bits));
  const int max_kbit_per_s = absl::GetFlag(FLAGS_max_kbit_per_s);
  if (max_kbit_per_s < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--max_kbit_per_s: must be >= 0 (0: the server's default), got ", max_kbit_per_s));
  }
  request.set_max_kbit_per_s(static_cast<uint32_t>(max_kbit_per_s));
  return request;
}

absl::StatusOr<ReconnectPolicy> ReconnectPolicyFromFlags() {
  ReconnectPolicy policy;
  policy.initial_backoff = absl::Milliseconds(absl::GetFlag(FLAGS_reconnect_initial_ms));
  policy.max_backoff = absl::Milliseconds(absl::GetFlag(FLAGS_reconnect_max_ms));
  policy.max_attempts = absl::GetFlag(FLAGS_reconnect_max_attempts);
  if (absl::Status status = ValidateReconnectPolicy(policy); !status.ok()) {
    // Name the flag, not the struct field.
    std::string message(status.message());
    absl::string_view rest = message;
    if (absl::ConsumePrefix(&rest, "reconnect.initial_backoff")) {
      return absl::InvalidArgumentError(absl::StrCat("--reconnect_initial_ms", rest));
    }
    if (absl::ConsumePrefix(&rest, "reconnect.max_backoff")) {
      return absl::InvalidArgumentError(absl::StrCat("--reconnect_max_ms", rest));
    }
    if (absl::ConsumePrefix(&rest, "reconnect.max_attempts")) {
      return absl::InvalidArgumentError(absl::StrCat("--reconnect_max_attempts", rest));
    }
    return status;
  }
  return policy;
}

}  // namespace smoke::client
