// Test helpers for the GPU tests. They run on whatever EGL offers, llvmpipe included, and fail
// loudly when no context can be made: only SMOKE_GPU_TESTS=off (for machines known to lack EGL)
// skips them.
#ifndef SMOKE_TESTS_GPU_GPU_TEST_ENV_H_
#define SMOKE_TESTS_GPU_GPU_TEST_ENV_H_

#include <cstdlib>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "gtest/gtest.h"
#include "server/sim/solver.h"

namespace smoke::testing {

inline bool GpuTestsOff() {
  const char* env = std::getenv("SMOKE_GPU_TESTS");
  return env != nullptr && std::string(env) == "off";
}

}  // namespace smoke::testing

// Skips the test when SMOKE_GPU_TESTS=off; otherwise GPU failures fail it.
#define SMOKE_SKIP_IF_GPU_TESTS_OFF()                                   \
  do {                                                                  \
    if (::smoke::testing::GpuTestsOff()) GTEST_SKIP() << "SMOKE_GPU_TESTS=off"; \
  } while (0)

#endif  // SMOKE_TESTS_GPU_GPU_TEST_ENV_H_
