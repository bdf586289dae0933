// smoke_client.h: the library, connection, room-management and room-geometry functions.
#include <chrono>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/c/c_handles.h"
#include "client/c/c_status.h"
#include "client/c/smoke_client.h"
#include "client/connection.h"
#include "google/protobuf/io/tokenizer.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "google/protobuf/text_format.h"
#include "grpcpp/grpcpp.h"
#include "smoke/v1/scenario.pb.h"
#include "smoke/v1/service.grpc.pb.h"

#ifndef SMOKE_PROJECT_VERSION
#error "SMOKE_PROJECT_VERSION must be defined by the build (the CMake project version)"
#endif

namespace {

using smoke::client::c_api::ReturnError;
using smoke::client::c_api::ReturnIndexPast;
using smoke::client::c_api::ReturnNull;
using smoke::client::c_api::ReturnOk;

#define SMOKE_STRINGIFY_(x) #x
#define SMOKE_STRINGIFY(x) SMOKE_STRINGIFY_(x)
constexpr char kHeaderVersion[] = SMOKE_STRINGIFY(SMOKE_CLIENT_VERSION_MAJOR) "." SMOKE_STRINGIFY(
    SMOKE_CLIENT_VERSION_MINOR) "." SMOKE_STRINGIFY(SMOKE_CLIENT_VERSION_PATCH);
// The header's macros and the library's SONAME both come from one number: the project's.
static_assert(std::string_view(kHeaderVersion) == SMOKE_PROJECT_VERSION,
              "SMOKE_CLIENT_VERSION_* in smoke_client.h differ from the CMake project version");

constexpr int32_t kDefaultConnectTimeoutMs = 5000;
constexpr int32_t kDefaultRpcTimeoutMs = 10000;

std::string OrEmpty(const char* s) { return s == nullptr ? std::string() : std::string(s); }

// Waits for a fresh channel to connect: OK when READY, Unavailable when the dial fails or
// `timeout` passes first.
absl::Status Dial(const smoke::client::Connection& connection, absl::Duration timeout) {
  const std::shared_ptr<grpc::Channel>& channel = connection.channel();
  const absl::Time deadline = absl::Now() + timeout;
  grpc_connectivity_state state = channel->GetState(/*try_to_connect=*/true);
  while (state != GRPC_CHANNEL_READY) {
    if (state == GRPC_CHANNEL_TRANSIENT_FAILURE || state == GRPC_CHANNEL_SHUTDOWN) {
      return absl::UnavailableError(
          absl::StrCat("cannot connect to ", connection.address(), " (the dial failed)"));
    }
    if (!channel->WaitForStateChange(state, absl::ToChronoTime(deadline))) {
      return absl::UnavailableError(absl::StrCat("cannot connect to ", connection.address(),
                                                 " within ", absl::FormatDuration(timeout)));
    }
    state = channel->GetState(/*try_to_connect=*/true);
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<smoke_connection>> OpenConnection(
    const smoke_connect_options& options) {
  if (options.struct_size != sizeof(smoke_connect_options)) {
    return absl::InvalidArgumentError(
        absl::StrCat("smoke_connect: options.struct_size is ", options.struct_size, ", expected ",
                     sizeof(smoke_connect_options), " (call smoke_connect_options_init)"));
  }
  if (options.connect_timeout_ms < 0 || options.rpc_timeout_ms <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("smoke_connect: connect_timeout_ms must be >= 0 and rpc_timeout_ms > 0, got ",
                     options.connect_timeout_ms, " and ", options.rpc_timeout_ms));
  }
  smoke::client::ConnectionOptions connection_options;
  connection_options.address = OrEmpty(options.address);
  connection_options.insecure = options.insecure != 0;
  connection_options.tls_ca_file = OrEmpty(options.tls_ca_file);
  connection_options.tls_cert_file = OrEmpty(options.tls_cert_file);
  connection_options.tls_key_file = OrEmpty(options.tls_key_file);
  connection_options.tls_server_name = OrEmpty(options.tls_server_name);
  connection_options.token = OrEmpty(options.token);
  absl::StatusOr<smoke::client::Connection> connection =
      smoke::client::Connection::Open(connection_options);
  if (!connection.ok()) return connection.status();
  if (options.connect_timeout_ms > 0) {
    absl::Status dialed = Dial(*connection, absl::Milliseconds(options.connect_timeout_ms));
    if (!dialed.ok()) return dialed;
  }
  return std::make_unique<smoke_connection>(*std::move(connection),
                                            absl::Milliseconds(options.rpc_timeout_ms));
}

// Collects TextFormat's parse errors as "line L column C: message" lines.
class ParseErrors final : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    absl::StrAppend(&text_, text_.empty() ? "" : "; ", "line ", line + 1, " column ", column + 1,
                    ": ", message);
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

absl::StatusOr<smoke::v1::Scenario> ParseScenario(const char* text) {
  smoke::v1::Scenario scenario;
  ParseErrors errors;
  google::protobuf::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  google::protobuf::io::ArrayInputStream input(text, static_cast<int>(std::strlen(text)));
  if (!parser.Parse(&input, &scenario)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "scenario_textproto: ", errors.text().empty() ? "does not parse" : errors.text()));
  }
  return scenario;
}

absl::Status CreateRoom(const smoke_connection& connection, const char* room_id,
                        const char* scenario_textproto, double time_scale) {
  absl::StatusOr<smoke::v1::Scenario> scenario = ParseScenario(scenario_textproto);
  if (!scenario.ok()) return scenario.status();
  smoke::v1::CreateRoomRequest request;
  request.set_room_id(room_id);
  *request.mutable_scenario() = *std::move(scenario);
  if (time_scale != 0.0) request.set_time_scale(time_scale);
  smoke::v1::RoomInfo reply;
  std::unique_ptr<grpc::ClientContext> context =
      connection.connection.NewContext(connection.rpc_timeout);
  return smoke::client::FromGrpcStatus(
      connection.connection.Stub()->CreateRoom(context.get(), request, &reply), "CreateRoom");
}

void CopyBox(const smoke::v1::Box& box, smoke_box* out) {
  out->min_m[0] = box.min_m().x();
  out->min_m[1] = box.min_m().y();
  out->min_m[2] = box.min_m().z();
  out->max_m[0] = box.max_m().x();
  out->max_m[1] = box.max_m().y();
  out->max_m[2] = box.max_m().z();
}

void CopyPoint(const smoke::v1::RoomGeometry::Point& point, smoke_point* out) {
  out->name = point.name().c_str();
  out->position_m[0] = point.position_m().x();
  out->position_m[1] = point.position_m().y();
  out->position_m[2] = point.position_m().z();
}

bool OpeningIsOpen(const smoke::v1::RoomInfo& info, const std::string& name) {
  for (const smoke::v1::OpeningState& state : info.status().openings()) {
    if (state.name() == name) return state.open();
  }
  return false;
}

}  // namespace

extern "C" {

const char* smoke_client_version(void) { return SMOKE_PROJECT_VERSION; }

const char* smoke_status_name(int status) { return smoke::client::c_api::StatusName(status); }

const char* smoke_last_error_message(void) { return smoke::client::c_api::LastErrorMessage(); }

void smoke_connect_options_init(smoke_connect_options* options) {
  if (options == nullptr) return;
  *options = smoke_connect_options{};
  options->struct_size = sizeof(smoke_connect_options);
  options->connect_timeout_ms = kDefaultConnectTimeoutMs;
  options->rpc_timeout_ms = kDefaultRpcTimeoutMs;
}

int smoke_connect(const smoke_connect_options* options, smoke_connection** out) {
  if (options == nullptr) return ReturnNull("smoke_connect", "options");
  if (out == nullptr) return ReturnNull("smoke_connect", "out");
  *out = nullptr;
  absl::StatusOr<std::unique_ptr<smoke_connection>> connection = OpenConnection(*options);
  if (!connection.ok()) return ReturnError(connection.status());
  *out = connection->release();
  return ReturnOk();
}

void smoke_connection_close(smoke_connection* connection) { delete connection; }

int smoke_connection_create_room(smoke_connection* connection, const char* room_id,
                                 const char* scenario_textproto, double time_scale) {
  constexpr char kFunction[] = "smoke_connection_create_room";
  if (connection == nullptr) return ReturnNull(kFunction, "connection");
  if (room_id == nullptr) return ReturnNull(kFunction, "room_id");
  if (scenario_textproto == nullptr) return ReturnNull(kFunction, "scenario_textproto");
  absl::Status created = CreateRoom(*connection, room_id, scenario_textproto, time_scale);
  return created.ok() ? ReturnOk() : ReturnError(created);
}

int smoke_connection_delete_room(smoke_connection* connection, const char* room_id) {
  constexpr char kFunction[] = "smoke_connection_delete_room";
  if (connection == nullptr) return ReturnNull(kFunction, "connection");
  if (room_id == nullptr) return ReturnNull(kFunction, "room_id");
  smoke::v1::DeleteRoomRequest request;
  request.set_room_id(room_id);
  smoke::v1::DeleteRoomResponse reply;
  std::unique_ptr<grpc::ClientContext> context =
      connection->connection.NewContext(connection->rpc_timeout);
  absl::Status deleted = smoke::client::FromGrpcStatus(
      connection->connection.Stub()->DeleteRoom(context.get(), request, &reply), "DeleteRoom");
  return deleted.ok() ? ReturnOk() : ReturnError(deleted);
}

int smoke_connection_get_room(smoke_connection* connection, const char* room_id, smoke_room** out) {
  constexpr char kFunction[] = "smoke_connection_get_room";
  if (connection == nullptr) return ReturnNull(kFunction, "connection");
  if (room_id == nullptr) return ReturnNull(kFunction, "room_id");
  if (out == nullptr) return ReturnNull(kFunction, "out");
  *out = nullptr;
  smoke::v1::GetRoomRequest request;
  request.set_room_id(room_id);
  auto room = std::make_unique<smoke_room>();
  std::unique_ptr<grpc::ClientContext> context =
      connection->connection.NewContext(connection->rpc_timeout);
  absl::Status got = smoke::client::FromGrpcStatus(
      connection->connection.Stub()->GetRoom(context.get(), request, &room->info), "GetRoom");
  if (!got.ok()) return ReturnError(got);
  *out = room.release();
  return ReturnOk();
}

void smoke_room_release(smoke_room* room) { delete room; }

int smoke_room_get_info(const smoke_room* room, smoke_room_info* out) {
  if (room == nullptr) return ReturnNull("smoke_room_get_info", "room");
  if (out == nullptr) return ReturnNull("smoke_room_get_info", "out");
  const smoke::v1::RoomInfo& info = room->info;
  *out = smoke_room_info{};
  out->room_id = info.room_id().c_str();
  out->scenario_name = info.scenario_name().c_str();
  out->backend = info.backend().c_str();
  out->size_m[0] = info.size_m().x();
  out->size_m[1] = info.size_m().y();
  out->size_m[2] = info.size_m().z();
  out->cell_size_m = info.cell_size_m();
  out->cells[0] = info.nx();
  out->cells[1] = info.ny();
  out->cells[2] = info.nz();
  out->dt_s = info.dt_s();
  out->particle_budget = info.particle_budget();
  out->space_count = static_cast<size_t>(info.geometry().spaces_size());
  out->solid_count = static_cast<size_t>(info.geometry().solids_size());
  out->opening_count = static_cast<size_t>(info.geometry().openings_size());
  out->fire_count = static_cast<size_t>(info.geometry().fires_size());
  out->probe_count = static_cast<size_t>(info.geometry().probes_size());
  return ReturnOk();
}

int smoke_room_get_space(const smoke_room* room, size_t index, smoke_space* out) {
  constexpr char kFunction[] = "smoke_room_get_space";
  if (room == nullptr) return ReturnNull(kFunction, "room");
  if (out == nullptr) return ReturnNull(kFunction, "out");
  const auto& spaces = room->info.geometry().spaces();
  const size_t count = static_cast<size_t>(spaces.size());
  if (index >= count) return ReturnIndexPast(kFunction, index, count, "spaces");
  const smoke::v1::RoomGeometry::Space& space = spaces[static_cast<int>(index)];
  out->name = space.name().c_str();
  CopyBox(space.box_m(), &out->box);
  return ReturnOk();
}

int smoke_room_get_solid(const smoke_room* room, size_t index, smoke_box* out) {
  constexpr char kFunction[] = "smoke_room_get_solid";
  if (room == nullptr) return ReturnNull(kFunction, "room");
  if (out == nullptr) return ReturnNull(kFunction, "out");
  const auto& solids = room->info.geometry().solids();
  const size_t count = static_cast<size_t>(solids.size());
  if (index >= count) return ReturnIndexPast(kFunction, index, count, "solids");
  CopyBox(solids[static_cast<int>(index)], out);
  return ReturnOk();
}

int smoke_room_get_opening(const smoke_room* room, size_t index, smoke_opening* out) {
  constexpr char kFunction[] = "smoke_room_get_opening";
  if (room == nullptr) return ReturnNull(kFunction, "room");
  if (out == nullptr) return ReturnNull(kFunction, "out");
  const auto& openings = room->info.geometry().openings();
  const size_t count = static_cast<size_t>(openings.size());
  if (index >= count) return ReturnIndexPast(kFunction, index, count, "openings");
  const smoke::v1::RoomGeometry::Opening& opening = openings[static_cast<int>(index)];
  out->name = opening.name().c_str();
  out->kind = static_cast<int>(opening.kind());
  out->internal = opening.internal() ? 1 : 0;
  out->open = OpeningIsOpen(room->info, opening.name()) ? 1 : 0;
  CopyBox(opening.box_m(), &out->box);
  out->space_a = opening.space_a().c_str();
  out->space_b = opening.space_b().c_str();
  return ReturnOk();
}

int smoke_room_get_fire(const smoke_room* room, size_t index, smoke_point* out) {
  constexpr char kFunction[] = "smoke_room_get_fire";
  if (room == nullptr) return ReturnNull(kFunction, "room");
  if (out == nullptr) return ReturnNull(kFunction, "out");
  const auto& fires = room->info.geometry().fires();
  const size_t count = static_cast<size_t>(fires.size());
  if (index >= count) return ReturnIndexPast(kFunction, index, count, "fires");
  CopyPoint(fires[static_cast<int>(index)], out);
  return ReturnOk();
}

int smoke_room_get_probe(const smoke_room* room, size_t index, smoke_point* out) {
  constexpr char kFunction[] = "smoke_room_get_probe";
  if (room == nullptr) return ReturnNull(kFunction, "room");
  if (out == nullptr) return ReturnNull(kFunction, "out");
  const auto& probes = room->info.geometry().probes();
  const size_t count = static_cast<size_t>(probes.size());
  if (index >= count) return ReturnIndexPast(kFunction, index, count, "probes");
  CopyPoint(probes[static_cast<int>(index)], out);
  return ReturnOk();
}

}  // extern "C"
