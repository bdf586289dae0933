// Request validation: every field of every SmokeService request is checked here before it
// reaches a room. Each error is InvalidArgument whose message starts with the field's path in
// the request ("lod", "region_of_interest.max_m.x", "scenario.fires[0].area_m2"), followed by
// the rule and the value found; limits are ResourceExhausted naming the flag that sets them.
//
// Thread-safety: stateless.
#ifndef SMOKE_SERVER_SERVICE_REQUEST_VALIDATION_H_
#define SMOKE_SERVER_SERVICE_REQUEST_VALIDATION_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "codec/axis_box.h"
#include "server/service/frame_setting.h"
#include "server/service/service_limits.h"
#include "smoke/v1/scenario.pb.h"
#include "smoke/v1/service.pb.h"

namespace smoke::service {

// [A-Za-z0-9_.-]{1,64}.
absl::Status ValidateRoomId(absl::string_view room_id);
// A fire or opening name: non-empty, at most scenario::kMaxNameBytes (existence is the room's
// NotFound).
absl::Status ValidateName(absl::string_view field, absl::string_view name);
// The slowest a room may run: a thousandth of real time.
inline constexpr double kMinTimeScale = 0.001;
// Finite, >= kMinTimeScale and <= max.
absl::Status ValidateTimeScale(absl::string_view field, double time_scale, double max);
absl::Status ValidateRate(absl::string_view field, double particles_per_s);

// The scenario a CreateRoom request describes, validated (scenario::ValidateScenario with this
// server's limits, field paths prefixed "scenario." for a whole scenario; a room alone is
// checked as "room...."), its particle budget set to the per-room limit when unset.
// ResourceExhausted when its grid, particle budget or a count of obstacles, openings, fires,
// events or probes is over the per-room limits (checked first: they are cheap). InvalidArgument
// "scenario.settings.dt_s" for a time step under Room::kMinDtS.
absl::StatusOr<smoke::v1::Scenario> ScenarioFromRequest(const smoke::v1::CreateRoomRequest& request,
                                                        const ServiceLimits& limits);

// The FrameSetting of a Subscribe request for a room stepping `dt_s` inside `room_bounds`.
absl::StatusOr<FrameSetting> SettingFromRequest(const smoke::v1::SubscribeRequest& request,
                                                double dt_s, const codec::AxisBox& room_bounds,
                                                const ServiceLimits& limits);

}  // namespace smoke::service

#endif  // SMOKE_SERVER_SERVICE_REQUEST_VALIDATION_H_
