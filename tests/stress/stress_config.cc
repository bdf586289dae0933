#include "tests/stress/stress_config.h"

#include <cmath>
#include <cstdlib>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "tests/stress/stress_case.h"

namespace smoke::testing {
namespace {

const char* Env(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr && value[0] != '\0' ? value : nullptr;
}

}  // namespace

absl::StatusOr<StressConfig> StressConfig::FromEnvironment() {
  StressConfig config;
  if (const char* v = Env("SMOKE_STRESS_SEED")) {
    uint64_t seed = 0;
    if (!absl::SimpleAtoi(v, &seed)) {
      return absl::InvalidArgumentError(
          absl::StrCat("SMOKE_STRESS_SEED: must be a whole number >= 0, got \"", v, "\""));
    }
    config.seed = seed;
  }
  if (const char* v = Env("SMOKE_STRESS_CASES")) {
    int64_t cases = 0;
    if (!absl::SimpleAtoi(v, &cases) || cases < 1) {
      return absl::InvalidArgumentError(
          absl::StrCat("SMOKE_STRESS_CASES: must be a whole number >= 1, got \"", v, "\""));
    }
    config.cases = cases;
  }
  if (const char* v = Env("SMOKE_STRESS_SECONDS")) {
    double seconds = 0.0;
    if (!absl::SimpleAtod(v, &seconds) || !std::isfinite(seconds) || seconds <= 0.0) {
      return absl::InvalidArgumentError(
          absl::StrCat("SMOKE_STRESS_SECONDS: must be a number of seconds > 0, got \"", v, "\""));
    }
    config.seconds = seconds;
  }
  return config;
}

int64_t StressConfig::DefaultCases(smoke::v1::Backend backend) {
  switch (backend) {
    case smoke::v1::BACKEND_REFERENCE:
      return 40;
    case smoke::v1::BACKEND_GPU:
      return 12;
    default:
      return 48;
  }
}

uint64_t StressConfig::DefaultSeed(smoke::v1::Backend backend, int64_t i) {
  uint64_t seed = kFirstSeed + 3 * static_cast<uint64_t>(i);
  while (StressBackendOf(seed) != backend) ++seed;
  return seed;
}

}  // namespace smoke::testing
