#include "server/service/request_validation.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "server/scenario/mesh_import.h"
#include "server/scenario/scenario_validator.h"
#include "server/service/room.h"
#include "server/service/room_simulation.h"
#include "server/sim/emitter.h"
#include "server/sim/model_params.h"

namespace smoke::service {
namespace {

absl::Status Invalid(absl::string_view field, absl::string_view why) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", why));
}

bool IsIdChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-' || c == '.';
}

absl::Status ValidateVec(absl::string_view field, const smoke::v1::Vec3& v) {
  for (const auto& [axis, value] : {std::pair{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}) {
    if (!std::isfinite(value)) {
      return Invalid(absl::StrCat(field, ".", axis), absl::StrCat("must be finite, got ", value));
    }
  }
  return absl::OkStatus();
}

// A mesh arrives as bytes and is voxelised here, before validation; the server reads no files.
absl::Status ResolveRequestMesh(smoke::v1::Room* room) {
  if (!room->has_mesh()) return absl::OkStatus();
  if (room->mesh().has_path()) {
    return Invalid("room.mesh.path",
                   "the server reads no files; send the mesh's bytes in room.mesh.data");
  }
  return scenario::ResolveMesh(room, "").status();
}

// A repeated field's count against the server's flag for it: cheap, so checked before the
// mesh and the validation, which are the expensive part of a request to refuse.
absl::Status CheckCount(absl::string_view path, int count, int limit, absl::string_view flag) {
  if (count <= limit) return absl::OkStatus();
  return absl::ResourceExhaustedError(absl::StrCat(path, ": ", count,
                                                   " is over this server's per-room limit of ",
                                                   limit, " (--", flag, ")"));
}

absl::Status CheckCounts(const smoke::v1::Scenario& scenario, const std::string& prefix,
                         const ServiceLimits& limits) {
  const smoke::v1::Room& room = scenario.room();
  const struct {
    const char* path;
    int count;
    int limit;
    const char* flag;
  } counts[] = {
      {"room.obstacles", room.obstacles_size(), limits.max_obstacles_per_room,
       "max_obstacles_per_room"},
      {"room.openings", room.openings_size(), limits.max_openings_per_room,
       "max_openings_per_room"},
      {"fires", scenario.fires_size(), limits.max_fires_per_room, "max_fires_per_room"},
      {"events", scenario.events_size(), limits.max_events_per_room, "max_events_per_room"},
      {"probes", scenario.probes_size(), limits.max_probes_per_room, "max_probes_per_room"},
  };
  for (const auto& c : counts) {
    if (absl::Status s = CheckCount(absl::StrCat(prefix, c.path), c.count, c.limit, c.flag);
        !s.ok()) {
      return s;
    }
  }
  return absl::OkStatus();
}

scenario::ScenarioLimits ValidatorLimits(const ServiceLimits& limits) {
  scenario::ScenarioLimits out;
  out.max_fires = limits.max_fires_per_room;
  out.max_events = limits.max_events_per_room;
  out.max_probes = limits.max_probes_per_room;
  out.max_openings = limits.max_openings_per_room;
  out.max_obstacles = limits.max_obstacles_per_room;
  return out;
}

}  // namespace

absl::Status ValidateRoomId(absl::string_view room_id) {
  if (room_id.empty() || room_id.size() > 64 ||
      !std::all_of(room_id.begin(), room_id.end(), IsIdChar)) {
    return Invalid("room_id", absl::StrCat("must match [A-Za-z0-9_.-]{1,64}, got \"",
                                           room_id.substr(0, 80), "\""));
  }
  return absl::OkStatus();
}

absl::Status ValidateName(absl::string_view field, absl::string_view name) {
  if (name.empty()) return Invalid(field, "is required");
  if (name.size() > static_cast<size_t>(scenario::kMaxNameBytes)) {
    return Invalid(field, absl::StrCat("must be at most ", scenario::kMaxNameBytes,
                                       " bytes, got ", name.size()));
  }
  return absl::OkStatus();
}

absl::Status ValidateTimeScale(absl::string_view field, double time_scale, double max) {
  // Below kMinTimeScale a step's wall-clock wait overflows the clock's nanoseconds (found by
  // tests/fuzz/request_fuzzer with 1e-306); a thousandth of real time is slow enough to study.
  if (!std::isfinite(time_scale) || time_scale < kMinTimeScale || time_scale > max) {
    return Invalid(field, absl::StrCat("must be in [", kMinTimeScale, ", ", max, "], got ",
                                       time_scale));
  }
  return absl::OkStatus();
}

absl::Status ValidateRate(absl::string_view field, double particles_per_s) {
  if (!std::isfinite(particles_per_s) || particles_per_s < 0.0 ||
      particles_per_s > sim::Emitter::kMaxRatePerS) {
    return Invalid(field, absl::StrCat("must be in [0, ", sim::Emitter::kMaxRatePerS, "], got ",
                                       particles_per_s));
  }
  return absl::OkStatus();
}

absl::StatusOr<smoke::v1::Scenario> ScenarioFromRequest(
    const smoke::v1::CreateRoomRequest& request, const ServiceLimits& limits) {
  if (absl::Status s = ValidateRoomId(request.room_id()); !s.ok()) return s;
  smoke::v1::Scenario scenario;
  std::string prefix;
  switch (request.source_case()) {
    case smoke::v1::CreateRoomRequest::kScenario:
      scenario = request.scenario();
      prefix = "scenario.";
      break;
    case smoke::v1::CreateRoomRequest::kRoom:
      *scenario.mutable_room() = request.room();
      scenario.set_name(request.room().name());
      break;
    default:
      return Invalid("source", "set scenario or room");
  }
  // The cell limit first: it is cheap, and the full validation of a room far over it (solids,
  // openings and fires placed on its grid) is the expensive part of a request to refuse. Only a
  // room whose size and cell size are finite and positive has a cell count; the validation
  // below gives the precise error for the others.
  const smoke::v1::Room& room = scenario.room();
  const bool sized = room.cell_size_m() > 0.0 && std::isfinite(room.cell_size_m()) &&
                     room.size_m().x() > 0.0 && std::isfinite(room.size_m().x()) &&
                     room.size_m().y() > 0.0 && std::isfinite(room.size_m().y()) &&
                     room.size_m().z() > 0.0 && std::isfinite(room.size_m().z());
  if (sized) {
    const double cells = static_cast<double>(RoomSimulation::CellsOf(room));
    if (cells > static_cast<double>(limits.max_cells_per_room)) {
      return absl::ResourceExhaustedError(absl::StrCat(
          prefix, "room: ", cells, " grid cells is over this server's per-room limit of ",
          limits.max_cells_per_room, " (--max_cells_per_room)"));
    }
  }
  if (absl::Status s = CheckCounts(scenario, prefix, limits); !s.ok()) return s;
  if (absl::Status s = ResolveRequestMesh(scenario.mutable_room()); !s.ok()) {
    return absl::Status(s.code(), absl::StrCat(prefix, s.message()));
  }
  // Again for the obstacles a mesh added.
  if (absl::Status s = CheckCounts(scenario, prefix, limits); !s.ok()) return s;
  if (absl::Status s = scenario::ValidateScenario(scenario, ValidatorLimits(limits)); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(prefix, s.message()));
  }
  // The validator allows any positive dt_s (smoke-sim may study tiny steps); a room on the
  // server must make progress (Room::kMinDtS).
  if (absl::StatusOr<sim::ModelParams> params = sim::ModelParams::FromSettings(scenario.settings());
      params.ok() && params->dt_s < Room::kMinDtS) {
    return Invalid(absl::StrCat(prefix, "settings.dt_s"),
                   absl::StrCat("must be >= ", Room::kMinDtS, " s on a server (a room's step "
                                "budget is ", Room::kMaxStepsPerTick, " steps per wake-up), got ",
                                params->dt_s));
  }
  if (request.has_time_scale()) {
    if (absl::Status s = ValidateTimeScale("time_scale", request.time_scale(), limits.max_time_scale);
        !s.ok()) {
      return s;
    }
  }
  smoke::v1::SimSettings* settings = scenario.mutable_settings();
  if (!settings->has_particle_budget()) {
    settings->set_particle_budget(limits.max_particles_per_room);
  } else if (settings->particle_budget() > limits.max_particles_per_room) {
    return absl::ResourceExhaustedError(absl::StrCat(
        prefix, "settings.particle_budget: ", settings->particle_budget(),
        " is over this server's per-room limit of ", limits.max_particles_per_room,
        " (--max_particles_per_room)"));
  }
  return scenario;
}

absl::StatusOr<FrameSetting> SettingFromRequest(const smoke::v1::SubscribeRequest& request,
                                                double dt_s, const codec::AxisBox& room_bounds,
                                                const ServiceLimits& limits) {
  FrameSetting setting;
  if (request.channels_size() == 0) {
    return Invalid("channels", "at least one of CHANNEL_GRID, CHANNEL_PARTICLES, CHANNEL_METRICS, "
                               "CHANNEL_SOOT, CHANNEL_TEMPERATURE");
  }
  for (int i = 0; i < request.channels_size(); ++i) {
    const std::string field = absl::StrCat("channels[", i, "]");
    bool* flag = nullptr;
    switch (request.channels(i)) {
      case smoke::v1::CHANNEL_GRID:
        flag = &setting.grid;
        break;
      case smoke::v1::CHANNEL_PARTICLES:
        flag = &setting.particles;
        break;
      case smoke::v1::CHANNEL_METRICS:
        flag = &setting.metrics;
        break;
      case smoke::v1::CHANNEL_SOOT:
        flag = &setting.soot;
        break;
      case smoke::v1::CHANNEL_TEMPERATURE:
        flag = &setting.temperature;
        break;
      default:
        return Invalid(field, absl::StrCat("unknown channel ", request.channels(i)));
    }
    if (*flag) return Invalid(field, "channel repeated");
    *flag = true;
  }
  const double rate_hz = request.has_rate_hz() ? request.rate_hz() : kDefaultRateHz;
  // From kMinRateHz on the frame period, 1 / (rate dt) steps, stays far inside uint64_t.
  if (!std::isfinite(rate_hz) || rate_hz < kMinRateHz || rate_hz > kMaxRateHz) {
    return Invalid("rate_hz", absl::StrCat("must be in [", kMinRateHz, ", ", kMaxRateHz, "], got ",
                                           rate_hz));
  }
  setting.period_ticks =
      static_cast<uint64_t>(std::max(1.0, std::round(1.0 / (rate_hz * dt_s))));
  if (request.lod() > 2) {
    return Invalid("lod", absl::StrCat("must be 0, 1 or 2, got ", request.lod()));
  }
  setting.lod = static_cast<int>(request.lod());
  if (request.has_region_of_interest()) {
    const smoke::v1::Box& box = request.region_of_interest();
    if (absl::Status s = ValidateVec("region_of_interest.min_m", box.min_m()); !s.ok()) return s;
    if (absl::Status s = ValidateVec("region_of_interest.max_m", box.max_m()); !s.ok()) return s;
    codec::AxisBox roi;
    roi.min_m = {box.min_m().x(), box.min_m().y(), box.min_m().z()};
    roi.max_m = {box.max_m().x(), box.max_m().y(), box.max_m().z()};
    static constexpr const char* kAxes[] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
      if (!(roi.min_m[a] < roi.max_m[a])) {
        return Invalid(absl::StrCat("region_of_interest.max_m.", kAxes[a]),
                       absl::StrCat("must be > min_m.", kAxes[a], " (", roi.min_m[a], "), got ",
                                    roi.max_m[a]));
      }
      if (roi.max_m[a] <= room_bounds.min_m[a] || roi.min_m[a] >= room_bounds.max_m[a]) {
        return Invalid("region_of_interest",
                       absl::StrCat("does not overlap the room on ", kAxes[a]));
      }
    }
    setting.roi_m = roi;
  }
  if (request.has_particle_budget()) {
    if (request.particle_budget() < 1 ||
        request.particle_budget() > static_cast<uint64_t>(limits.max_particles_per_room)) {
      return Invalid("particle_budget", absl::StrCat("must be in [1, ", limits.max_particles_per_room,
                                                     "], got ", request.particle_budget()));
    }
    setting.particle_budget = request.particle_budget();
  }
  if (request.has_position_bits()) {
    if (request.position_bits() < 4 || request.position_bits() > 20) {
      return Invalid("position_bits",
                     absl::StrCat("must be in [4, 20], got ", request.position_bits()));
    }
    setting.position_bits = static_cast<int>(request.position_bits());
  }
  if (request.has_max_position_error_m()) {
    const double error_m = request.max_position_error_m();
    if (!(error_m >= kMinPositionErrorM && error_m <= kMaxPositionErrorM)) {
      return Invalid("max_position_error_m", absl::StrCat("must be in [", kMinPositionErrorM, ", ",
                                                          kMaxPositionErrorM, "] m, got ", error_m));
    }
    setting.max_position_error_m = error_m;
  }
  if (request.has_heat_bits()) {
    if (request.heat_bits() < 1 || request.heat_bits() > 8) {
      return Invalid("heat_bits", absl::StrCat("must be in [1, 8], got ", request.heat_bits()));
    }
    setting.heat_bits = static_cast<int>(request.heat_bits());
  }
  setting.max_kbit_per_s = request.max_kbit_per_s();  // 0: the default; FrameHub snaps it
  return setting;
}

}  // namespace smoke::service
