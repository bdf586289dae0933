// The C API's error channel: absl::Status inside, an int code plus the calling thread's last
// message at the C boundary (smoke_client.h, "Errors").
//
//   int smoke_something(...) {
//     if (absl::Status s = DoIt(); !s.ok()) return ReturnError(s);
//     return ReturnOk();
//   }
//
// The message lives in a thread_local string, so it is per thread and needs no lock; the
// pointer LastErrorMessage() returns stays valid until the same thread's next Return*().
#ifndef SMOKE_CLIENT_C_C_STATUS_H_
#define SMOKE_CLIENT_C_C_STATUS_H_

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace smoke::client::c_api {

// Clears the thread's message; SMOKE_OK.
int ReturnOk();
// Records `status`'s message for the thread; its code (the gRPC number). `status` must not be OK.
int ReturnError(const absl::Status& status);
// Records `message`; `code` (a client-side code such as SMOKE_NO_NEW_FRAME).
int ReturnCode(int code, absl::string_view message);
// InvalidArgument "<function>: <what> is null".
int ReturnNull(absl::string_view function, absl::string_view what);
// OutOfRange "<function>: index <index> past the <count> <what>".
int ReturnIndexPast(absl::string_view function, size_t index, size_t count, absl::string_view what);

const char* LastErrorMessage();
const char* StatusName(int code);

}  // namespace smoke::client::c_api

#endif  // SMOKE_CLIENT_C_C_STATUS_H_
