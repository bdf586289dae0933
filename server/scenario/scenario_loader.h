// Scenario loader: turns a `.textproto` scenario file (schema: proto/smoke/v1/scenario.proto,
// format: scenarios/README.md) into a validated smoke::v1::Scenario. A room's mesh
// (Room.mesh, a level's geometry) is resolved into obstacles on the way (mesh_import.h), its
// path taken relative to the scenario file's folder, so the scenario returned has no mesh.
//
//   absl::StatusOr<smoke::v1::Scenario> scenario =
//       smoke::scenario::LoadScenarioFile("scenarios/closed-room.textproto");
//   if (!scenario.ok()) return scenario.status();  // "<path>:12:5: ..." or "<path>: room...."
//
// Parsing is strict: unknown fields, unknown enum names, a singular field given twice and
// malformed text are errors. Protobuf's parser warnings (with our settings it only warns about
// fields marked `deprecated`) are treated as errors too: a scenario is a specification, so
// nothing the parser flags is dropped or merely logged. Every message names the source and the
// 1-based line and column of the token at fault (protobuf notices some problems, such as an
// unknown field name or enum value, one token late; those are moved back); when the parser
// reports several problems, all are included, separated by "; ".
//
// Thread-safety: every function is thread-compatible and keeps no state; call them from any
// number of threads at once.
#ifndef SMOKE_SERVER_SCENARIO_SCENARIO_LOADER_H_
#define SMOKE_SERVER_SCENARIO_SCENARIO_LOADER_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "google/protobuf/message.h"
#include "server/scenario/mesh_import.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::scenario {

// Largest scenario file LoadScenarioFile reads. Real scenarios are a few KiB; the cap keeps a
// wrong path (a log, a device) from being read into memory.
inline constexpr int64_t kMaxScenarioFileBytes = int64_t{16} << 20;  // 16 MiB

// Parses protobuf text format into `*message` (cleared first) with the strict rules above.
// Works for any message type, e.g. a SimSettings override. On failure returns InvalidArgument
// "<source_name>:<line>:<column>: <parser message>" and leaves `*message` unspecified.
// `source_name` is only used in messages ("<text>" is a fine name for an in-memory string).
absl::Status ParseTextMessage(absl::string_view text, absl::string_view source_name,
                              google::protobuf::Message* message);

// Parses a scenario from text format. Does NOT validate: call ValidateScenario (or use
// LoadScenarioFile) before handing the result to the simulation. Errors as ParseTextMessage.
absl::StatusOr<smoke::v1::Scenario> ParseScenarioText(absl::string_view text,
                                                      absl::string_view source_name);

// Reads, parses, resolves the mesh of (ResolveMesh, with the folder of `path` as base) and
// validates the scenario file at `path`. Every error message starts with `path`. Codes:
//   NotFound            the file (or a directory on its path) does not exist;
//   PermissionDenied    it may not be read;
//   FailedPrecondition  it is not a regular file (a directory, a FIFO, a device) or reading failed;
//   ResourceExhausted   it is larger than kMaxScenarioFileBytes;
//   InvalidArgument     it does not parse ("<path>:<line>:<col>: ...") or does not validate
//                       ("<path>: <field path>: ...", see scenario_validator.h);
//   any of ResolveMesh's codes for the room's mesh ("<path>: room.mesh...: ...").
absl::StatusOr<smoke::v1::Scenario> LoadScenarioFile(const std::string& path);
// The same, and on success `*report` (when not null) says what the mesh import did
// (report->had_mesh is false for a room without a mesh).
absl::StatusOr<smoke::v1::Scenario> LoadScenarioFile(const std::string& path,
                                                     MeshImportReport* report);

// Reads the whole regular file at `path`, at most `max_bytes` (never more, even when the file
// grows while it is read). Messages start with `path`; codes as LoadScenarioFile's first four
// (ResourceExhausted for a file over `max_bytes`).
absl::StatusOr<std::string> ReadRegularFile(const std::string& path, int64_t max_bytes);

}  // namespace smoke::scenario

#endif  // SMOKE_SERVER_SCENARIO_SCENARIO_LOADER_H_
