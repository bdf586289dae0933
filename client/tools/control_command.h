// smoke-client's room controls, for instructors and scripts: list the rooms, show one's status,
// pause, resume, reset or delete it, change its time scale, ignite, change or extinguish a fire,
// open or close an opening, each one RPC to the server (service.proto) with the connection
// flags' credentials (an observer's token gets PERMISSION_DENIED for all but rooms and status).
//
//   ControlRequest request;
//   absl::Status st = ParseControl("ignite", {"kitchen", "pan"}, &request);  // usage check
//   if (st.ok()) st = RunControl(connection, request, stdout);               // "ignited ..."
//
// ParseControl checks the arguments before anything connects (InvalidArgument: a usage error);
// RunControl's errors are the server's status (NOT_FOUND for an unknown room, fire or opening,
// FAILED_PRECONDITION for hrr on a bare model source, ...), from FromGrpcStatus.
//
// Thread-safety: stateless.
#ifndef SMOKE_CLIENT_TOOLS_CONTROL_COMMAND_H_
#define SMOKE_CLIENT_TOOLS_CONTROL_COMMAND_H_

#include <cstdio>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "client/connection.h"

namespace smoke::client {

struct ControlRequest {
  std::string action;  // a ControlActions() name
  std::string room_id;
  std::string target;  // the fire or opening
  double value = 0.0;  // hrr's kW, timescale's factor
};

// The actions and their arguments, one line each, for --help and errors.
const std::vector<std::string>& ControlActions();
// Whether `action` is one of ControlActions().
bool IsControlAction(const std::string& action);

absl::Status ParseControl(const std::string& action, const std::vector<std::string>& args,
                          ControlRequest* out);

// Issues the request and prints what the server answered (one line per room for "rooms").
absl::Status RunControl(const Connection& connection, const ControlRequest& request,
                        std::FILE* out);

}  // namespace smoke::client

#endif  // SMOKE_CLIENT_TOOLS_CONTROL_COMMAND_H_
