// StressConfig: how long the stress suite runs, from the environment.
//
//   SMOKE_STRESS_SEED=<seed>   replay exactly that one case (on the backend the seed picks;
//                              the other backends' tests skip)
//   SMOKE_STRESS_CASES=<n>     run n cases per backend (default kDefaultCases[backend])
//   SMOKE_STRESS_SECONDS=<s>   run cases until s seconds of wall time per backend have passed
//
// With neither CASES nor SECONDS set the run is the bounded CI run: the default case counts,
// stopped early (with a note) should a loaded machine take more than kDefaultCapSeconds. With
// SECONDS alone the case count is unbounded; with both, whichever ends first.
//
// Errors: InvalidArgument naming the variable for a value that is not a whole number (SEED,
// CASES >= 1) or a number of seconds > 0. Thread-safety: FromEnvironment reads getenv only.
#ifndef SMOKE_TESTS_STRESS_STRESS_CONFIG_H_
#define SMOKE_TESTS_STRESS_STRESS_CONFIG_H_

#include <cstdint>
#include <optional>

#include "absl/status/statusor.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::testing {

struct StressConfig {
  // Seconds one backend's default run may take before it stops early.
  static constexpr double kDefaultCapSeconds = 20.0;
  // The default seeds: a backend's i-th is the first seed >= kFirstSeed + 3 i that picks it.
  static constexpr uint64_t kFirstSeed = 20261214;

  std::optional<uint64_t> seed;
  std::optional<int64_t> cases;
  std::optional<double> seconds;

  static absl::StatusOr<StressConfig> FromEnvironment();

  // The default number of cases for `backend` in the bounded run.
  static int64_t DefaultCases(smoke::v1::Backend backend);
  // The i-th default seed of `backend` (seed % 3 selects the backend, stress_case.h).
  static uint64_t DefaultSeed(smoke::v1::Backend backend, int64_t i);
};

}  // namespace smoke::testing

#endif  // SMOKE_TESTS_STRESS_STRESS_CONFIG_H_
