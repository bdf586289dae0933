// The randomised stress suite (ctest label `stress`): seeded random scenarios (stress_case.h) run
// on every backend, reference, cpu and gpu (llvmpipe where there is no GPU), with every invariant
// of tests/support/simulation_invariants.h checked after EVERY step and the live controls
// applied between steps. A failing case prints its seed, the way to replay it alone
// (SMOKE_STRESS_SEED) and the whole scenario as textproto; SMOKE_STRESS_CASES and
// SMOKE_STRESS_SECONDS make a long run (stress_config.h, docs/reliability.md).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "server/backends/backend_factory.h"
#include "server/scenario/scenario_validator.h"
#include "server/sim/simulation.h"
#include "tests/gpu/gpu_test_env.h"
#include "tests/stress/stress_case.h"
#include "tests/stress/stress_config.h"
#include "tests/support/simulation_invariants.h"
#include "tests/support/status_matchers.h"

namespace smoke::testing {
namespace {

struct StressTotals {
  int64_t cases = 0;
  int64_t steps = 0;
  int64_t particle_steps = 0;  // sum over the checked steps of the particles alive
  int64_t max_alive = 0;
};

std::string SolverNameOf(smoke::v1::Backend backend) {
  switch (backend) {
    case smoke::v1::BACKEND_REFERENCE:
      return "reference";
    case smoke::v1::BACKEND_GPU:
      return "gpu";
    default:
      return "cpu";
  }
}

// Validates, builds and runs one case, checking every invariant at t = 0 and after every step.
absl::Status RunStressCase(const StressCase& c, StressTotals* totals) {
  if (absl::Status valid = scenario::ValidateScenario(c.scenario); !valid.ok()) {
    return absl::InternalError(
        absl::StrCat("the generated scenario does not validate: ", valid.ToString()));
  }
  sim::SolverOptions options(c.threads);
  options.factory = backends::AnySolverFactory();
  absl::StatusOr<std::unique_ptr<sim::Simulation>> created =
      sim::Simulation::Create(c.scenario, options);
  if (!created.ok()) {
    return absl::Status(created.status().code(),
                        absl::StrCat("Simulation::Create: ", created.status().message()));
  }
  sim::Simulation& sim = **created;
  if (sim.solver().name() != SolverNameOf(c.backend)) {
    return absl::InternalError(absl::StrCat("asked for backend ", SolverNameOf(c.backend),
                                            ", the simulation runs ", sim.solver().name()));
  }
  SimulationInvariants invariants(c.scenario, sim);
  if (absl::Status st = invariants.Check(sim); !st.ok()) {
    return absl::Status(st.code(), absl::StrCat(st.message(), " (t = 0)"));
  }
  size_t next_action = 0;
  for (int step = 1; step <= c.steps; ++step) {
    for (; next_action < c.actions.size() && c.actions[next_action].step == step; ++next_action) {
      if (absl::Status st = c.actions[next_action].ApplyTo(sim); !st.ok()) return st;
    }
    if (absl::Status st = invariants.StepAndCheck(sim, 1); !st.ok()) return st;
    ++totals->steps;
    totals->particle_steps += sim.counters().alive;
  }
  ++totals->cases;
  totals->max_alive = std::max(totals->max_alive, invariants.max_alive());
  return absl::OkStatus();
}

class StressTest : public ::testing::TestWithParam<smoke::v1::Backend> {};

TEST_P(StressTest, RandomScenariosKeepEveryInvariant) {
  const smoke::v1::Backend backend = GetParam();
  if (backend == smoke::v1::BACKEND_GPU) SMOKE_SKIP_IF_GPU_TESTS_OFF();
  SMOKE_ASSERT_OK_AND_ASSIGN(const StressConfig config, StressConfig::FromEnvironment());
  if (config.seed.has_value() && StressBackendOf(*config.seed) != backend) {
    GTEST_SKIP() << "SMOKE_STRESS_SEED=" << *config.seed << " runs on "
                 << StressBackendName(StressBackendOf(*config.seed));
  }
  const bool bounded = !config.cases.has_value() && !config.seconds.has_value();
  const int64_t max_cases = config.seed.has_value() ? 1
                            : config.cases.has_value()
                                ? *config.cases
                                : (bounded ? StressConfig::DefaultCases(backend) : INT64_MAX);
  const double max_seconds = config.seconds.has_value() ? *config.seconds
                             : bounded ? StressConfig::kDefaultCapSeconds
                                       : 1e300;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed_s = [&start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  StressTotals totals;
  uint64_t last_seed = 0;
  for (int64_t i = 0; i < max_cases; ++i) {
    if (i > 0 && elapsed_s() >= max_seconds) {
      if (bounded) {
        std::printf("note: stopped after %lld of %lld cases at the %.0f s cap\n",
                    static_cast<long long>(i), static_cast<long long>(max_cases), max_seconds);
      }
      break;
    }
    const uint64_t seed =
        config.seed.has_value() ? *config.seed : StressConfig::DefaultSeed(backend, i);
    const StressCase c = MakeStressCase(seed);
    last_seed = seed;
    if (absl::Status st = RunStressCase(c, &totals); !st.ok()) {
      FAIL() << st << "\n" << c.Describe();
    }
  }
  std::printf("%s: %lld cases (seeds %llu..%llu), %lld steps, %lld particle-steps, at most "
              "%lld particles, %.1f s\n",
              StressBackendName(backend).c_str(), static_cast<long long>(totals.cases),
              static_cast<unsigned long long>(config.seed.value_or(
                  StressConfig::DefaultSeed(backend, 0))),
              static_cast<unsigned long long>(last_seed),
              static_cast<long long>(totals.steps),
              static_cast<long long>(totals.particle_steps),
              static_cast<long long>(totals.max_alive), elapsed_s());
  EXPECT_GT(totals.cases, 0);
}

INSTANTIATE_TEST_SUITE_P(Stress, StressTest,
                         ::testing::Values(smoke::v1::BACKEND_REFERENCE, smoke::v1::BACKEND_CPU,
                                           smoke::v1::BACKEND_GPU),
                         [](const ::testing::TestParamInfo<smoke::v1::Backend>& param_info) {
                           return StressBackendName(param_info.param);
                         });

// --- the generator itself ----------------------------------------------------------------------

// Replay rests on this: a seed gives the same case, byte for byte, every time.
TEST(StressCaseTest, SameSeedGivesTheSameCase) {
  for (uint64_t seed : {uint64_t{0}, uint64_t{1}, uint64_t{2}, StressConfig::kFirstSeed}) {
    const StressCase a = MakeStressCase(seed);
    const StressCase b = MakeStressCase(seed);
    EXPECT_EQ(a.scenario.SerializeAsString(), b.scenario.SerializeAsString()) << seed;
    EXPECT_EQ(a.Describe(), b.Describe()) << seed;
    EXPECT_EQ(a.backend, StressBackendOf(seed));
  }
  EXPECT_NE(MakeStressCase(7).scenario.SerializeAsString(),
            MakeStressCase(10).scenario.SerializeAsString());
}

// Every case the generator makes must validate; this checks far more seeds than the suite runs
// (validation only, no simulation).
TEST(StressCaseTest, ThousandsOfGeneratedCasesAllValidate) {
  for (uint64_t seed = 0; seed < 3000; ++seed) {
    const StressCase c = MakeStressCase(seed);
    const absl::Status valid = scenario::ValidateScenario(c.scenario);
    ASSERT_TRUE(valid.ok()) << valid << "\n" << c.Describe();
  }
}

// The default run's seeds, together, reach every feature the suite claims to stress: each HRR
// curve kind and t-squared class, bare sources, every wall for an opening, every sample level,
// wall and bias mode, tiny rooms, obstacles, timed events of each kind, opening toggles, a fire
// put out and relit, and controls that must be refused.
TEST(StressCaseTest, DefaultSeedsCoverEveryFeature) {
  std::set<std::string> seen;
  for (smoke::v1::Backend backend :
       {smoke::v1::BACKEND_REFERENCE, smoke::v1::BACKEND_CPU, smoke::v1::BACKEND_GPU}) {
    for (int64_t i = 0; i < StressConfig::DefaultCases(backend); ++i) {
      const StressCase c = MakeStressCase(StressConfig::DefaultSeed(backend, i));
      seen.insert("backend " + StressBackendName(c.backend));
      const smoke::v1::Scenario& s = c.scenario;
      for (const smoke::v1::Fire& f : s.fires()) {
        switch (f.hrr().shape_case()) {
          case smoke::v1::HrrCurve::kSteady:
            seen.insert("steady");
            break;
          case smoke::v1::HrrCurve::kTSquared:
            seen.insert(f.hrr().t_squared().growth() == smoke::v1::FIRE_GROWTH_UNSPECIFIED
                            ? std::string("t-squared alpha")
                            : "t-squared " +
                                  smoke::v1::FireGrowth_Name(f.hrr().t_squared().growth()));
            break;
          case smoke::v1::HrrCurve::kLinearRamp:
            seen.insert("linear ramp");
            break;
          case smoke::v1::HrrCurve::kTable:
            seen.insert("table");
            break;
          case smoke::v1::HrrCurve::SHAPE_NOT_SET:
            seen.insert("bare source");
            break;
        }
        if (!f.ignited()) seen.insert("fire not ignited at t = 0");
      }
      for (const smoke::v1::Opening& o : s.room().openings()) {
        seen.insert("opening in " + smoke::v1::Wall_Name(o.wall()));
      }
      if (s.room().obstacles_size() > 0) seen.insert("obstacle");
      if (s.room().size_m().x() < 3 * s.room().cell_size_m() ||
          s.room().size_m().y() < 3 * s.room().cell_size_m() ||
          s.room().size_m().z() < 3 * s.room().cell_size_m()) {
        seen.insert("room one or two cells across");
      }
      seen.insert("sample levels " + std::to_string(s.settings().has_sample_levels()
                                                        ? s.settings().sample_levels()
                                                        : 3));
      seen.insert("wall mode " + smoke::v1::WallMode_Name(s.settings().wall_mode()));
      seen.insert("bias mode " + smoke::v1::BiasMode_Name(s.settings().bias_mode()));
      for (const smoke::v1::Event& e : s.events()) {
        seen.insert("event " + std::to_string(e.action_case()));
      }
      std::set<std::string> put_out;
      for (const StressAction& a : c.actions) {
        if (a.expected != absl::StatusCode::kOk) seen.insert("refused control");
        if (a.kind == StressAction::Kind::kSetOpening && a.expected == absl::StatusCode::kOk) {
          seen.insert("opening toggled");
        }
        if (a.kind == StressAction::Kind::kExtinguish) put_out.insert(a.name);
        if (a.kind == StressAction::Kind::kIgnite && put_out.count(a.name) > 0) {
          seen.insert("fire put out and relit");
        }
      }
    }
  }
  std::vector<std::string> wanted = {
      "backend Reference", "backend Cpu", "backend Gpu", "steady", "t-squared alpha",
      "linear ramp", "table", "bare source", "fire not ignited at t = 0", "obstacle",
      "room one or two cells across", "sample levels 1", "sample levels 2", "sample levels 3",
      "refused control", "opening toggled", "fire put out and relit"};
  for (int g = smoke::v1::FIRE_GROWTH_SLOW; g <= smoke::v1::FIRE_GROWTH_ULTRA_FAST; ++g) {
    wanted.push_back("t-squared " + smoke::v1::FireGrowth_Name(g));
  }
  for (int w = smoke::v1::WALL_X_MIN; w <= smoke::v1::WALL_CEILING; ++w) {
    wanted.push_back("opening in " + smoke::v1::Wall_Name(static_cast<smoke::v1::Wall>(w)));
  }
  for (int m = smoke::v1::WALL_MODE_SATURATED; m <= smoke::v1::WALL_MODE_MIRROR; ++m) {
    wanted.push_back("wall mode " + smoke::v1::WallMode_Name(static_cast<smoke::v1::WallMode>(m)));
  }
  for (int m = smoke::v1::BIAS_MODE_MULTIPLY; m <= smoke::v1::BIAS_MODE_RELATIVE; ++m) {
    wanted.push_back("bias mode " + smoke::v1::BiasMode_Name(static_cast<smoke::v1::BiasMode>(m)));
  }
  for (int a = smoke::v1::Event::kIgniteFire; a <= smoke::v1::Event::kSetOpening; ++a) {
    wanted.push_back("event " + std::to_string(a));
  }
  for (const std::string& w : wanted) EXPECT_EQ(seen.count(w), 1u) << "no default case has: " << w;
}

// Sets an environment variable for the test's scope and restores what was there before.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (old_.has_value()) {
      setenv(name_, old_->c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// A bad environment is refused with the variable's name, not run as something else.
TEST(StressConfigTest, BadEnvironmentIsRefusedByName) {
  {
    ScopedEnv cases("SMOKE_STRESS_CASES", "ten");
    EXPECT_THAT(StressConfig::FromEnvironment(),
                StatusIs(absl::StatusCode::kInvalidArgument,
                         "SMOKE_STRESS_CASES: must be a whole"));
  }
  {
    ScopedEnv seconds("SMOKE_STRESS_SECONDS", "-3");
    EXPECT_THAT(StressConfig::FromEnvironment(),
                StatusIs(absl::StatusCode::kInvalidArgument, "SMOKE_STRESS_SECONDS: must be"));
  }
  {
    ScopedEnv seed("SMOKE_STRESS_SEED", "42");
    SMOKE_ASSERT_OK_AND_ASSIGN(const StressConfig config, StressConfig::FromEnvironment());
    EXPECT_EQ(config.seed, uint64_t{42});
  }
}

}  // namespace
}  // namespace smoke::testing
