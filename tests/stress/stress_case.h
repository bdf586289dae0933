// StressCase: one randomised stress scenario, built from nothing but a seed. MakeStressCase(seed)
// draws a room (1 to ~24 cells a side, cell sizes 0.05 to 0.5 m, obstacles, openings in any of
// the six walls), model settings anywhere in their documented ranges (dt, speed, rho0, sample
// levels, wall and bias modes, mixing) kept inside the validator's step-length cap, fires of every
// kind (bare sources, steady, the four t-squared classes and explicit alphas, linear ramps,
// tables; ignited or not), timed events, probes, and a list of live controls applied between
// steps (openings toggled, fires put out with and without a decay and re-ignited, HRR and rate
// changes, and controls that must be refused).
//
//   const StressCase c = MakeStressCase(seed);
//   ASSERT_THAT(scenario::ValidateScenario(c.scenario), IsOk()) << c.Describe();
//
// The seed fixes everything, the backend included (seed % 3: reference, cpu, gpu), so
// SMOKE_STRESS_SEED=<seed> replays exactly one case (docs/reliability.md). Every case is meant to
// be VALID: a case the validator refuses is a bug in the generator or the validator, and the
// suite fails on it. Sizes are bounded per backend so that a case runs in well under a second
// (reference and llvmpipe are slow).
//
// Thread-safety: MakeStressCase is pure; StressCase is a value.
#ifndef SMOKE_TESTS_STRESS_STRESS_CASE_H_
#define SMOKE_TESTS_STRESS_STRESS_CASE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "server/sim/simulation.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::testing {

// A live control, applied to the simulation just before step `step` (1-based).
struct StressAction {
  enum class Kind { kSetOpening, kIgnite, kExtinguish, kSetHrr, kSetRate };
  int step = 0;
  Kind kind = Kind::kIgnite;
  std::string name;  // the fire or opening
  bool open = false;  // kSetOpening
  bool has_decay = false;  // kExtinguish: an explicit decay (else the fire's own)
  double value = 0.0;  // decay_s, hrr_kw or particles_per_s
  // The code the control must return: kFailedPrecondition for an HRR on a bare source or a
  // particle rate on a physical fire, kNotFound for a name the room does not have.
  absl::StatusCode expected = absl::StatusCode::kOk;

  std::string Describe() const;
  // Applies the control and checks it returned `expected` (InvalidArgument-free: the values are
  // in range). Returns Internal naming the action when the code differs.
  absl::Status ApplyTo(sim::Simulation& sim) const;
};

struct StressCase {
  uint64_t seed = 0;
  smoke::v1::Backend backend = smoke::v1::BACKEND_CPU;
  smoke::v1::Scenario scenario;
  int steps = 0;  // how many steps to run
  int threads = 1;  // solver worker threads (cpu backend)
  std::vector<StressAction> actions;  // in step order

  // The seed, how to replay it, the scenario as textproto and the live controls.
  std::string Describe() const;
};

// The backend a seed runs on: seed % 3 picks reference, cpu, gpu.
smoke::v1::Backend StressBackendOf(uint64_t seed);
// "Reference", "Cpu" or "Gpu".
std::string StressBackendName(smoke::v1::Backend backend);

StressCase MakeStressCase(uint64_t seed);

}  // namespace smoke::testing

#endif  // SMOKE_TESTS_STRESS_STRESS_CASE_H_
