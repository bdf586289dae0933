// smoke_client.h: the subscription and frame functions.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/c/c_handles.h"
#include "client/c/c_status.h"
#include "client/c/smoke_client.h"
#include "client/frame_subscription.h"
#include "client/room_replica.h"
#include "codec/frame_codec.h"
#include "smoke/v1/frame.pb.h"
#include "smoke/v1/service.pb.h"

namespace {

using smoke::client::ConnectionState;
using smoke::client::RoomSnapshot;
using smoke::client::c_api::ReturnCode;
using smoke::client::c_api::ReturnError;
using smoke::client::c_api::ReturnIndexPast;
using smoke::client::c_api::ReturnNull;
using smoke::client::c_api::ReturnOk;

// The default: what every client draws; the fields are asked for by name.
constexpr uint32_t kDefaultChannels =
    SMOKE_CHANNEL_GRID | SMOKE_CHANNEL_PARTICLES | SMOKE_CHANNEL_METRICS;
constexpr uint32_t kAllChannels = kDefaultChannels | SMOKE_CHANNEL_SOOT | SMOKE_CHANNEL_TEMPERATURE;
constexpr int32_t kDefaultConnectTimeoutMs = 5000;
// How often smoke_subscription_wait_frame looks whether the subscription has failed.
constexpr absl::Duration kWaitSlice = absl::Milliseconds(20);

void SetBox(const smoke_box& box, smoke::v1::Box* out) {
  out->mutable_min_m()->set_x(box.min_m[0]);
  out->mutable_min_m()->set_y(box.min_m[1]);
  out->mutable_min_m()->set_z(box.min_m[2]);
  out->mutable_max_m()->set_x(box.max_m[0]);
  out->mutable_max_m()->set_y(box.max_m[1]);
  out->mutable_max_m()->set_z(box.max_m[2]);
}

// The SubscribeRequest of `settings`: a 0 leaves an optional field unset; every other value is
// sent as is, for the server to check.
smoke::v1::SubscribeRequest ToRequest(const char* room_id,
                                      const smoke_subscribe_settings& settings) {
  smoke::v1::SubscribeRequest request;
  request.set_room_id(room_id);
  if ((settings.channels & SMOKE_CHANNEL_GRID) != 0) {
    request.add_channels(smoke::v1::CHANNEL_GRID);
  }
  if ((settings.channels & SMOKE_CHANNEL_PARTICLES) != 0) {
    request.add_channels(smoke::v1::CHANNEL_PARTICLES);
  }
  if ((settings.channels & SMOKE_CHANNEL_METRICS) != 0) {
    request.add_channels(smoke::v1::CHANNEL_METRICS);
  }
  if ((settings.channels & SMOKE_CHANNEL_SOOT) != 0) request.add_channels(smoke::v1::CHANNEL_SOOT);
  if ((settings.channels & SMOKE_CHANNEL_TEMPERATURE) != 0) {
    request.add_channels(smoke::v1::CHANNEL_TEMPERATURE);
  }
  if (settings.rate_hz != 0.0) request.set_rate_hz(settings.rate_hz);
  request.set_lod(settings.lod);
  if (settings.has_region_of_interest != 0) {
    SetBox(settings.region_of_interest, request.mutable_region_of_interest());
  }
  if (settings.particle_budget != 0) request.set_particle_budget(settings.particle_budget);
  if (settings.position_bits != 0) request.set_position_bits(settings.position_bits);
  if (settings.max_position_error_m != 0.0) {
    request.set_max_position_error_m(settings.max_position_error_m);
  }
  if (settings.heat_bits != 0) request.set_heat_bits(settings.heat_bits);
  if (settings.max_kbit_per_s != 0) request.set_max_kbit_per_s(settings.max_kbit_per_s);
  return request;
}

absl::Status CheckSettings(const char* room_id, const smoke_subscribe_settings& settings) {
  if (room_id[0] == '\0') return absl::InvalidArgumentError("smoke_subscribe: room_id is empty");
  if (settings.struct_size != sizeof(smoke_subscribe_settings)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "smoke_subscribe: settings.struct_size is ", settings.struct_size, ", expected ",
        sizeof(smoke_subscribe_settings), " (call smoke_subscribe_settings_init)"));
  }
  if ((settings.channels & ~kAllChannels) != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("smoke_subscribe: settings.channels has unknown bits: ", settings.channels));
  }
  if (settings.max_reconnect_attempts < 0 || settings.connect_timeout_ms <= 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "smoke_subscribe: settings.max_reconnect_attempts must be >= 0 and connect_timeout_ms "
        "> 0, got ",
        settings.max_reconnect_attempts, " and ", settings.connect_timeout_ms));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<smoke_subscription>> StartSubscription(
    const smoke_connection& connection, const char* room_id,
    const smoke_subscribe_settings& settings) {
  if (absl::Status checked = CheckSettings(room_id, settings); !checked.ok()) return checked;
  smoke::client::RoomReplicaOptions options;
  options.subscription.request = ToRequest(room_id, settings);
  options.subscription.reconnect.max_attempts = settings.max_reconnect_attempts;
  options.subscription.reconnect.connect_timeout = absl::Milliseconds(settings.connect_timeout_ms);
  absl::StatusOr<std::unique_ptr<smoke::client::RoomReplica>> replica =
      smoke::client::RoomReplica::Start(connection.connection, std::move(options));
  if (!replica.ok()) return replica.status();
  auto subscription = std::make_unique<smoke_subscription>();
  subscription->replica = *std::move(replica);
  return subscription;
}

// The newest snapshot when it is newer than the last one taken (and marks it taken), else null.
std::shared_ptr<const RoomSnapshot> TakeNewer(smoke_subscription& subscription) {
  std::shared_ptr<const RoomSnapshot> snapshot = subscription.replica->Snapshot();
  absl::MutexLock lock(&subscription.mu);
  if (snapshot == nullptr || snapshot->sequence <= subscription.last_taken) return nullptr;
  subscription.last_taken = snapshot->sequence;
  return snapshot;
}

bool HasNewer(smoke_subscription& subscription) {
  std::shared_ptr<const RoomSnapshot> snapshot = subscription.replica->Snapshot();
  absl::MutexLock lock(&subscription.mu);
  return snapshot != nullptr && snapshot->sequence > subscription.last_taken;
}

// The error that ended the subscription, or OK while it runs.
absl::Status FailureOf(smoke_subscription& subscription) {
  if (subscription.replica->Stats().stream.state != ConnectionState::kFailed) {
    return absl::OkStatus();
  }
  absl::Status failed = subscription.replica->Wait(absl::ZeroDuration());
  return failed.ok() ? absl::UnknownError("subscription failed without an error") : failed;
}

std::unique_ptr<smoke_frame> MakeFrame(std::shared_ptr<const RoomSnapshot> snapshot) {
  auto frame = std::make_unique<smoke_frame>();
  const smoke::codec::DecodedFrame& decoded = snapshot->frame;
  if (decoded.has_grid) decoded.grid.FillDensity(&frame->density);
  if (decoded.has_particles) {
    const smoke::codec::DecodedParticles& particles = decoded.particles;
    frame->positions_xyz.resize(3 * particles.size());
    for (size_t i = 0; i < particles.size(); ++i) {
      frame->positions_xyz[3 * i] = particles.x[i];
      frame->positions_xyz[3 * i + 1] = particles.y[i];
      frame->positions_xyz[3 * i + 2] = particles.z[i];
    }
  }
  frame->snapshot = std::move(snapshot);
  return frame;
}

int ToStateCode(ConnectionState state) {
  switch (state) {
    case ConnectionState::kConnecting:
      return SMOKE_STATE_CONNECTING;
    case ConnectionState::kStreaming:
      return SMOKE_STATE_STREAMING;
    case ConnectionState::kReconnecting:
      return SMOKE_STATE_RECONNECTING;
    case ConnectionState::kFailed:
      return SMOKE_STATE_FAILED;
    case ConnectionState::kStopped:
      return SMOKE_STATE_STOPPED;
  }
  return SMOKE_STATE_FAILED;
}

const smoke::v1::FrameMetrics& MetricsOf(const smoke_frame& frame) {
  return frame.snapshot->frame.metrics;
}

}  // namespace

extern "C" {

void smoke_subscribe_settings_init(smoke_subscribe_settings* settings) {
  if (settings == nullptr) return;
  *settings = smoke_subscribe_settings{};
  settings->struct_size = sizeof(smoke_subscribe_settings);
  settings->channels = kDefaultChannels;
  settings->connect_timeout_ms = kDefaultConnectTimeoutMs;
}

int smoke_subscribe(smoke_connection* connection, const char* room_id,
                    const smoke_subscribe_settings* settings, smoke_subscription** out) {
  if (connection == nullptr) return ReturnNull("smoke_subscribe", "connection");
  if (room_id == nullptr) return ReturnNull("smoke_subscribe", "room_id");
  if (out == nullptr) return ReturnNull("smoke_subscribe", "out");
  *out = nullptr;
  smoke_subscribe_settings defaults;
  smoke_subscribe_settings_init(&defaults);
  absl::StatusOr<std::unique_ptr<smoke_subscription>> subscription =
      StartSubscription(*connection, room_id, settings != nullptr ? *settings : defaults);
  if (!subscription.ok()) return ReturnError(subscription.status());
  *out = subscription->release();
  return ReturnOk();
}

void smoke_subscription_close(smoke_subscription* subscription) { delete subscription; }

int smoke_subscription_take_frame(smoke_subscription* subscription, smoke_frame** out) {
  if (subscription == nullptr) return ReturnNull("smoke_subscription_take_frame", "subscription");
  if (out == nullptr) return ReturnNull("smoke_subscription_take_frame", "out");
  *out = nullptr;
  std::shared_ptr<const RoomSnapshot> snapshot = TakeNewer(*subscription);
  if (snapshot != nullptr) {
    *out = MakeFrame(std::move(snapshot)).release();
    return ReturnOk();
  }
  if (absl::Status failed = FailureOf(*subscription); !failed.ok()) return ReturnError(failed);
  return ReturnCode(SMOKE_NO_NEW_FRAME, "no frame newer than the last one taken");
}

int smoke_subscription_wait_frame(smoke_subscription* subscription, int32_t timeout_ms) {
  if (subscription == nullptr) return ReturnNull("smoke_subscription_wait_frame", "subscription");
  const absl::Time deadline = absl::Now() + absl::Milliseconds(std::max(timeout_ms, 0));
  while (true) {
    if (HasNewer(*subscription)) return ReturnOk();
    if (absl::Status failed = FailureOf(*subscription); !failed.ok()) return ReturnError(failed);
    const absl::Duration left = deadline - absl::Now();
    if (left <= absl::ZeroDuration()) {
      return ReturnCode(SMOKE_DEADLINE_EXCEEDED,
                        absl::StrCat("no new frame within ", timeout_ms, " ms"));
    }
    uint64_t last_taken;
    {
      absl::MutexLock lock(&subscription->mu);
      last_taken = subscription->last_taken;
    }
    subscription->replica->WaitForSnapshot(last_taken, std::min(left, kWaitSlice));
  }
}

int smoke_subscription_get_stats(const smoke_subscription* subscription,
                                 smoke_subscription_stats* out) {
  if (subscription == nullptr) return ReturnNull("smoke_subscription_get_stats", "subscription");
  if (out == nullptr) return ReturnNull("smoke_subscription_get_stats", "out");
  const smoke::client::ReplicaStats stats = subscription->replica->Stats();
  *out = smoke_subscription_stats{};
  out->state = ToStateCode(stats.stream.state);
  out->frames_received = stats.stream.frames;
  out->bytes_received = stats.stream.bytes;
  out->frames_per_s = stats.stream.frames_per_s;
  out->kbit_per_s = stats.stream.kbit_per_s;
  out->frames_decoded = stats.snapshots;
  out->reconnects = stats.stream.reconnects;
  out->server_dropped_frames = stats.stream.server_dropped_frames;
  out->last_error = static_cast<int>(stats.stream.last_error.code());
  return ReturnOk();
}

void smoke_frame_release(smoke_frame* frame) { delete frame; }

int smoke_frame_get_info(const smoke_frame* frame, smoke_frame_info* out) {
  if (frame == nullptr) return ReturnNull("smoke_frame_get_info", "frame");
  if (out == nullptr) return ReturnNull("smoke_frame_get_info", "out");
  const RoomSnapshot& snapshot = *frame->snapshot;
  *out = smoke_frame_info{};
  out->room_id = snapshot.frame.room_id.c_str();
  out->sequence = snapshot.sequence;
  out->stream_epoch = snapshot.stream_epoch;
  out->tick = snapshot.frame.tick;
  out->time_s = snapshot.frame.time_s;
  out->tick_time_unix_us = snapshot.tick_time_unix_us;
  out->has_grid = snapshot.frame.has_grid ? 1 : 0;
  out->has_particles = snapshot.frame.has_particles ? 1 : 0;
  return ReturnOk();
}

int smoke_frame_get_grid(const smoke_frame* frame, smoke_grid* out) {
  if (frame == nullptr) return ReturnNull("smoke_frame_get_grid", "frame");
  if (out == nullptr) return ReturnNull("smoke_frame_get_grid", "out");
  const smoke::codec::DecodedFrame& decoded = frame->snapshot->frame;
  if (!decoded.has_grid) {
    return ReturnCode(SMOKE_NOT_IN_FRAME, "smoke_frame_get_grid: the frame has no grid");
  }
  const smoke::codec::GridGeometry& geometry = decoded.grid.geometry;
  const double coded_cell_m = geometry.cell_size_m * geometry.factor();
  *out = smoke_grid{};
  for (int axis = 0; axis < 3; ++axis) {
    out->dims[axis] = static_cast<uint32_t>(geometry.size[axis]);
    out->origin_m[axis] = coded_cell_m * geometry.origin[axis];
  }
  out->room_cells[0] = static_cast<uint32_t>(geometry.nx);
  out->room_cells[1] = static_cast<uint32_t>(geometry.ny);
  out->room_cells[2] = static_cast<uint32_t>(geometry.nz);
  out->cell_size_m = coded_cell_m;
  out->lod = static_cast<uint32_t>(geometry.lod);
  out->max_abs_error = decoded.grid.max_abs_error;
  out->density = frame->density.data();
  return ReturnOk();
}

int smoke_frame_get_particles(const smoke_frame* frame, smoke_particles* out) {
  if (frame == nullptr) return ReturnNull("smoke_frame_get_particles", "frame");
  if (out == nullptr) return ReturnNull("smoke_frame_get_particles", "out");
  const smoke::codec::DecodedFrame& decoded = frame->snapshot->frame;
  if (!decoded.has_particles) {
    return ReturnCode(SMOKE_NOT_IN_FRAME, "smoke_frame_get_particles: the frame has no particles");
  }
  const smoke::codec::DecodedParticles& particles = decoded.particles;
  *out = smoke_particles{};
  out->count = particles.size();
  out->positions_xyz = frame->positions_xyz.data();
  out->heat = particles.heat.data();
  out->soot_kg = particles.has_soot ? particles.soot_kg.data() : nullptr;
  out->weight = particles.weight;
  out->alive = particles.alive;
  out->max_position_error_m = particles.max_position_error_m;
  return ReturnOk();
}

namespace {

void FillField(const smoke::codec::DecodedField& field, smoke_field* out) {
  *out = smoke_field{};
  for (int axis = 0; axis < 3; ++axis) out->dims[axis] = static_cast<uint32_t>(field.size[axis]);
  out->room_cells[0] = static_cast<uint32_t>(field.nx);
  out->room_cells[1] = static_cast<uint32_t>(field.ny);
  out->room_cells[2] = static_cast<uint32_t>(field.nz);
  out->cell_size_m = field.cell_size_m * (1 << field.lod);
  out->lod = static_cast<uint32_t>(field.lod);
  out->min_value = field.min;
  out->max_value = field.max;
  out->max_abs_error = field.max_abs_error;
  out->values = field.values.data();
}

}  // namespace

int smoke_frame_get_soot(const smoke_frame* frame, smoke_field* out) {
  if (frame == nullptr) return ReturnNull("smoke_frame_get_soot", "frame");
  if (out == nullptr) return ReturnNull("smoke_frame_get_soot", "out");
  const smoke::codec::DecodedFrame& decoded = frame->snapshot->frame;
  if (!decoded.has_soot) {
    return ReturnCode(SMOKE_NOT_IN_FRAME, "smoke_frame_get_soot: the frame has no soot field");
  }
  FillField(decoded.soot_kg_m3, out);
  return ReturnOk();
}

int smoke_frame_get_temperature(const smoke_frame* frame, smoke_field* out) {
  if (frame == nullptr) return ReturnNull("smoke_frame_get_temperature", "frame");
  if (out == nullptr) return ReturnNull("smoke_frame_get_temperature", "out");
  const smoke::codec::DecodedFrame& decoded = frame->snapshot->frame;
  if (!decoded.has_temperature) {
    return ReturnCode(SMOKE_NOT_IN_FRAME,
                      "smoke_frame_get_temperature: the frame has no temperature field");
  }
  FillField(decoded.temperature_c, out);
  return ReturnOk();
}

int smoke_frame_get_metrics(const smoke_frame* frame, smoke_metrics* out) {
  if (frame == nullptr) return ReturnNull("smoke_frame_get_metrics", "frame");
  if (out == nullptr) return ReturnNull("smoke_frame_get_metrics", "out");
  const smoke::v1::FrameMetrics& metrics = MetricsOf(*frame);
  *out = smoke_metrics{};
  out->layer_height_m = metrics.layer_height_m();
  out->particles_alive = metrics.particles().alive();
  out->particles_emitted = metrics.particles().emitted();
  out->particles_exited = metrics.particles().exited();
  out->particles_refused = metrics.particles().refused();
  out->particles_sent = metrics.particles().sent();
  out->space_count = static_cast<size_t>(metrics.spaces_size());
  out->probe_count = static_cast<size_t>(metrics.probes_size());
  out->fire_count = static_cast<size_t>(metrics.fires_size());
  return ReturnOk();
}

int smoke_frame_get_space(const smoke_frame* frame, size_t index, smoke_space_reading* out) {
  constexpr char kFunction[] = "smoke_frame_get_space";
  if (frame == nullptr) return ReturnNull(kFunction, "frame");
  if (out == nullptr) return ReturnNull(kFunction, "out");
  const auto& spaces = MetricsOf(*frame).spaces();
  const size_t count = static_cast<size_t>(spaces.size());
  if (index >= count) return ReturnIndexPast(kFunction, index, count, "spaces");
  const smoke::v1::SpaceReading& space = spaces[static_cast<int>(index)];
  out->name = space.name().c_str();
  out->layer_height_m = space.layer_height_m();
  out->layer_height_thermal_m = space.layer_height_thermal_m();
  out->upper_temperature_c = space.upper_temperature_c();
  out->lower_temperature_c = space.lower_temperature_c();
  out->soot_kg = space.soot_kg();
  return ReturnOk();
}

int smoke_frame_get_probe(const smoke_frame* frame, size_t index, smoke_probe_reading* out) {
  constexpr char kFunction[] = "smoke_frame_get_probe";
  if (frame == nullptr) return ReturnNull(kFunction, "frame");
  if (out == nullptr) return ReturnNull(kFunction, "out");
  const auto& probes = MetricsOf(*frame).probes();
  const size_t count = static_cast<size_t>(probes.size());
  if (index >= count) return ReturnIndexPast(kFunction, index, count, "probes");
  const smoke::v1::ProbeReading& probe = probes[static_cast<int>(index)];
  out->name = probe.name().c_str();
  out->particles_per_cell = probe.particles_per_cell();
  out->visibility_m = probe.visibility_m();
  out->soot_kg_m3 = probe.soot_kg_m3();
  out->value_count = static_cast<size_t>(probe.values_size());
  return ReturnOk();
}

int smoke_frame_get_probe_value(const smoke_frame* frame, size_t probe_index, size_t value_index,
                                const char** name, double* value) {
  constexpr char kFunction[] = "smoke_frame_get_probe_value";
  if (frame == nullptr) return ReturnNull(kFunction, "frame");
  if (name == nullptr) return ReturnNull(kFunction, "name");
  if (value == nullptr) return ReturnNull(kFunction, "value");
  const auto& probes = MetricsOf(*frame).probes();
  const size_t probe_count = static_cast<size_t>(probes.size());
  if (probe_index >= probe_count) {
    return ReturnIndexPast(kFunction, probe_index, probe_count, "probes");
  }
  const auto& values = probes[static_cast<int>(probe_index)].values();
  const size_t value_count = static_cast<size_t>(values.size());
  if (value_index >= value_count) {
    return ReturnIndexPast(kFunction, value_index, value_count, "values of the probe");
  }
  const smoke::v1::NamedValue& named = values[static_cast<int>(value_index)];
  *name = named.name().c_str();
  *value = named.value();
  return ReturnOk();
}

int smoke_frame_get_fire(const smoke_frame* frame, size_t index, smoke_fire_reading* out) {
  constexpr char kFunction[] = "smoke_frame_get_fire";
  if (frame == nullptr) return ReturnNull(kFunction, "frame");
  if (out == nullptr) return ReturnNull(kFunction, "out");
  const auto& fires = MetricsOf(*frame).fires();
  const size_t count = static_cast<size_t>(fires.size());
  if (index >= count) return ReturnIndexPast(kFunction, index, count, "fires");
  const smoke::v1::FireReading& fire = fires[static_cast<int>(index)];
  out->name = fire.name().c_str();
  out->burning = fire.burning() ? 1 : 0;
  out->hrr_kw = fire.hrr_kw();
  out->emission_particles_per_s = fire.emission_particles_per_s();
  return ReturnOk();
}

}  // extern "C"
