#include "client/reconnect_backoff.h"

#include <algorithm>
#include <vector>

#include "gtest/gtest.h"
#include "tests/support/status_matchers.h"

namespace smoke::client {
namespace {

using ::smoke::testing::StatusIs;

TEST(ClientReconnectBackoffTest, GrowsExponentiallyWithinTheJitterAndStaysCapped) {
  ReconnectPolicy policy;
  policy.initial_backoff = absl::Milliseconds(100);
  policy.max_backoff = absl::Seconds(1);
  policy.multiplier = 2.0;
  policy.jitter = 0.2;
  SMOKE_ASSERT_OK_AND_ASSIGN(ReconnectBackoff backoff, ReconnectBackoff::Create(policy, 1));
  for (int n = 0; n < 12; ++n) {
    const double base_s = std::min(1.0, 0.1 * (1 << n));
    const double wait_s = absl::ToDoubleSeconds(backoff.Next());
    EXPECT_GE(wait_s, base_s * 0.8 - 1e-9) << "attempt " << n;
    EXPECT_LE(wait_s, std::min(1.0, base_s * 1.2) + 1e-9) << "attempt " << n;
  }
  EXPECT_EQ(backoff.attempt(), 12);
  backoff.Reset();
  const double first_s = absl::ToDoubleSeconds(backoff.Next());
  EXPECT_GE(first_s, 0.08 - 1e-9);
  EXPECT_LE(first_s, 0.12 + 1e-9);
}

TEST(ClientReconnectBackoffTest, JitterIsSeededAndSpreadsClients) {
  ReconnectPolicy policy;
  auto waits = [&policy](uint64_t seed) {
    absl::StatusOr<ReconnectBackoff> backoff = ReconnectBackoff::Create(policy, seed);
    EXPECT_TRUE(backoff.ok());
    std::vector<absl::Duration> out;
    for (int i = 0; i < 5; ++i) out.push_back(backoff->Next());
    return out;
  };
  EXPECT_EQ(waits(7), waits(7));
  EXPECT_NE(waits(7), waits(8));  // two clients do not retry in lockstep
  policy.jitter = 0.0;
  EXPECT_EQ(waits(7), waits(8));
  EXPECT_EQ(waits(7)[2], absl::Milliseconds(1000));  // 250 ms x 2 x 2
}

TEST(ClientReconnectBackoffTest, RejectsBadPoliciesNamingTheField) {
  struct Case {
    const char* field;
    void (*mutate)(ReconnectPolicy*);
  };
  const Case cases[] = {
      {"initial_backoff", [](ReconnectPolicy* p) { p->initial_backoff = absl::ZeroDuration(); }},
      {"initial_backoff",
       [](ReconnectPolicy* p) { p->initial_backoff = absl::InfiniteDuration(); }},
      {"max_backoff", [](ReconnectPolicy* p) { p->max_backoff = absl::Milliseconds(10); }},
      {"multiplier", [](ReconnectPolicy* p) { p->multiplier = 0.5; }},
      {"jitter", [](ReconnectPolicy* p) { p->jitter = 1.0; }},
      {"jitter", [](ReconnectPolicy* p) { p->jitter = -0.1; }},
      {"max_attempts", [](ReconnectPolicy* p) { p->max_attempts = -1; }},
      {"connect_timeout", [](ReconnectPolicy* p) { p->connect_timeout = absl::ZeroDuration(); }},
  };
  for (const Case& c : cases) {
    ReconnectPolicy policy;
    c.mutate(&policy);
    EXPECT_THAT(ReconnectBackoff::Create(policy, 1),
                StatusIs(absl::StatusCode::kInvalidArgument, std::string("reconnect.") + c.field));
  }
}

}  // namespace
}  // namespace smoke::client
