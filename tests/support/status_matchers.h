// Test-only GoogleMock matchers for absl::Status and absl::StatusOr (Abseil 20220623 ships none).
//
//   EXPECT_THAT(ParseThing(bad), StatusIs(absl::StatusCode::kInvalidArgument, "room.size_m.x"));
//   EXPECT_THAT(ParseThing(good), IsOk());
//
// StatusIs matches a Status or a StatusOr whose code equals `code` and whose message contains
// `substring` (empty: any message).
#ifndef SMOKE_TESTS_SUPPORT_STATUS_MATCHERS_H_
#define SMOKE_TESTS_SUPPORT_STATUS_MATCHERS_H_

#include <ostream>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"

namespace smoke::testing {

inline const absl::Status& GetStatus(const absl::Status& status) { return status; }
template <typename T>
const absl::Status& GetStatus(const absl::StatusOr<T>& status_or) {
  return status_or.status();
}

MATCHER_P2(StatusIs, code, substring,
           absl::StrCat("has status code ", absl::StatusCodeToString(code),
                        " and a message containing \"", std::string(substring), "\"")) {
  const absl::Status& status = GetStatus(arg);
  *result_listener << "whose status is " << status;
  return status.code() == code &&
         status.message().find(std::string(substring)) != absl::string_view::npos;
}

MATCHER(IsOk, "is OK") {
  const absl::Status& status = GetStatus(arg);
  *result_listener << "whose status is " << status;
  return status.ok();
}

}  // namespace smoke::testing

#define SMOKE_ASSERT_OK_AND_ASSIGN(lhs, expr)                       \
  SMOKE_ASSERT_OK_AND_ASSIGN_IMPL(SMOKE_CONCAT(_status_or_, __LINE__), lhs, expr)
#define SMOKE_CONCAT_INNER(a, b) a##b
#define SMOKE_CONCAT(a, b) SMOKE_CONCAT_INNER(a, b)
#define SMOKE_ASSERT_OK_AND_ASSIGN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                    \
  ASSERT_TRUE(tmp.ok()) << tmp.status();                \
  lhs = std::move(tmp).value()

#endif  // SMOKE_TESTS_SUPPORT_STATUS_MATCHERS_H_
