#include "client/c/c_status.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "client/c/smoke_client.h"

namespace smoke::client::c_api {
namespace {

std::string& ThreadMessage() {
  thread_local std::string message;
  return message;
}

}  // namespace

int ReturnOk() {
  ThreadMessage().clear();
  return SMOKE_OK;
}

int ReturnError(const absl::Status& status) {
  // An OK status here is a bug of the caller; report it as INTERNAL rather than success.
  if (status.ok()) return ReturnCode(SMOKE_INTERNAL, "error reported with an OK status");
  return ReturnCode(static_cast<int>(status.code()), status.message());
}

int ReturnCode(int code, absl::string_view message) {
  ThreadMessage().assign(message.data(), message.size());
  return code;
}

int ReturnNull(absl::string_view function, absl::string_view what) {
  return ReturnCode(SMOKE_INVALID_ARGUMENT, absl::StrCat(function, ": ", what, " is null"));
}

int ReturnIndexPast(absl::string_view function, size_t index, size_t count,
                    absl::string_view what) {
  return ReturnCode(SMOKE_OUT_OF_RANGE,
                    absl::StrCat(function, ": index ", index, " past the ", count, " ", what));
}

const char* LastErrorMessage() { return ThreadMessage().c_str(); }

const char* StatusName(int code) {
  switch (code) {
    case SMOKE_OK:
      return "OK";
    case SMOKE_CANCELLED:
      return "CANCELLED";
    case SMOKE_UNKNOWN:
      return "UNKNOWN";
    case SMOKE_INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case SMOKE_DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case SMOKE_NOT_FOUND:
      return "NOT_FOUND";
    case SMOKE_ALREADY_EXISTS:
      return "ALREADY_EXISTS";
    case SMOKE_PERMISSION_DENIED:
      return "PERMISSION_DENIED";
    case SMOKE_RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case SMOKE_FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case SMOKE_ABORTED:
      return "ABORTED";
    case SMOKE_OUT_OF_RANGE:
      return "OUT_OF_RANGE";
    case SMOKE_UNIMPLEMENTED:
      return "UNIMPLEMENTED";
    case SMOKE_INTERNAL:
      return "INTERNAL";
    case SMOKE_UNAVAILABLE:
      return "UNAVAILABLE";
    case SMOKE_DATA_LOSS:
      return "DATA_LOSS";
    case SMOKE_UNAUTHENTICATED:
      return "UNAUTHENTICATED";
    case SMOKE_NO_NEW_FRAME:
      return "NO_NEW_FRAME";
    case SMOKE_NOT_IN_FRAME:
      return "NOT_IN_FRAME";
    default:
      return "UNKNOWN_CODE";
  }
}

}  // namespace smoke::client::c_api
