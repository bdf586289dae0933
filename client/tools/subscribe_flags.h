// The stream-settings and reconnect flags of smoke-client's live subcommands (watch, record,
// render): --channels, --rate_hz, --lod, --roi, --particle_budget, --position_bits,
// --max_position_error_m, --heat_bits, --reconnect_initial_ms, --reconnect_max_ms,
// --reconnect_max_attempts. Linking this library defines them; the functions read them after
// absl::ParseCommandLine. Errors: InvalidArgument naming the flag (the server checks the
// ranges again and answers INVALID_ARGUMENT naming the request field).
#ifndef SMOKE_CLIENT_TOOLS_SUBSCRIBE_FLAGS_H_
#define SMOKE_CLIENT_TOOLS_SUBSCRIBE_FLAGS_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/reconnect_backoff.h"
#include "smoke/v1/service.pb.h"

namespace smoke::client {

// The request for `room_id`; `default_channels` when --channels is empty.
absl::StatusOr<smoke::v1::SubscribeRequest> SubscribeRequestFromFlags(
    const std::string& room_id, const std::vector<smoke::v1::Channel>& default_channels);

absl::StatusOr<ReconnectPolicy> ReconnectPolicyFromFlags();

// The names of the flags above, for the subcommands' flag checks.
const std::vector<std::string>& SubscribeFlagNames();

// "grid,particles" -> channels; InvalidArgument naming an unknown or repeated one.
absl::StatusOr<std::vector<smoke::v1::Channel>> ParseChannels(const std::string& text);

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_TOOLS_SUBSCRIBE_FLAGS_H_
