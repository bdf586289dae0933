// The optimised CPU solver against the reference: one step from identical state, determinism
// across thread counts, and aggregate behaviour over a run.
//
// Tolerances. The two compute the same sums grouped differently (per cell a0 + h a1 against
// per particle sum of f (b0 + h b1)), so one step agrees to float rounding: 1e-5 m. Over a run
// rounding differences flip the odd particle across a cell boundary and the two trajectories
// decorrelate particle by particle, so only aggregates are compared: the vertical profile within
// 15 % of its peak and the layer height within two cells.
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "gtest/gtest.h"
#include "rng/counter_rng.h"
#include "server/sim/simulation.h"
#include "server/sim/vertical_profile.h"
#include "tests/sim/sim_test_util.h"
#include "tests/support/aggregate_parity.h"

namespace smoke::sim {
namespace {

// `compression`: whether the compression flow runs (the one-step test steps two solvers whose
// simulations ran differently, so their cell maps would carry different flows).
std::unique_ptr<Simulation> MakeSim(smoke::v1::Backend backend, int threads,
                                    bool compression = true) {
  smoke::v1::Scenario scenario = smoke::testing::SmallFireScenario(backend);
  if (!compression) scenario.mutable_settings()->set_compression_relaxation_s(0.0);
  absl::StatusOr<std::unique_ptr<Simulation>> sim =
      Simulation::Create(scenario, SolverOptions(threads));
  EXPECT_TRUE(sim.ok()) << sim.status();
  return *std::move(sim);
}

std::map<uint32_t, std::array<float, 4>> ById(const Solver& solver) {
  ParticleSet p;
  EXPECT_TRUE(solver.ReadParticles(&p).ok());
  std::map<uint32_t, std::array<float, 4>> out;
  for (size_t i = 0; i < p.size(); ++i) out[p.id[i]] = {p.x[i], p.y[i], p.z[i], p.heat[i]};
  return out;
}

TEST(BackendParityTest, OneStepFromIdenticalStateAgreesToRounding) {
  std::unique_ptr<Simulation> ref = MakeSim(smoke::v1::BACKEND_REFERENCE, 1, false);
  ASSERT_TRUE(ref->RunUntil(5.0).ok());  // a realistic state: plume, ceiling layer
  ParticleSet state;
  ASSERT_TRUE(ref->solver().ReadParticles(&state).ok());
  ASSERT_GT(state.size(), 5'000u);

  std::unique_ptr<Simulation> cpu = MakeSim(smoke::v1::BACKEND_CPU, 2, false);
  ASSERT_TRUE(cpu->solver().SetParticles(state).ok());
  ASSERT_TRUE(ref->solver().SetParticles(state).ok());
  std::vector<uint32_t> ref_before, cpu_before;
  ASSERT_TRUE(ref->solver().ReadDensity(&ref_before).ok());
  ASSERT_TRUE(cpu->solver().ReadDensity(&cpu_before).ok());
  EXPECT_EQ(ref_before, cpu_before);

  ASSERT_TRUE(ref->solver().Step({}).ok());
  ASSERT_TRUE(cpu->solver().Step({}).ok());
  const auto a = ById(ref->solver());
  const auto b = ById(cpu->solver());
  ASSERT_EQ(a.size(), b.size());
  float worst = 0.0f;
  for (const auto& [id, pa] : a) {
    const auto it = b.find(id);
    ASSERT_NE(it, b.end()) << id;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(pa[c] - it->second[c]));
    EXPECT_FLOAT_EQ(pa[3], it->second[3]);
  }
  EXPECT_LT(worst, 1e-5f);
  std::vector<uint32_t> ref_after, cpu_after;
  ASSERT_TRUE(ref->solver().ReadDensity(&ref_after).ok());
  ASSERT_TRUE(cpu->solver().ReadDensity(&cpu_after).ok());
  int64_t differing = 0;
  for (size_t i = 0; i < ref_after.size(); ++i) differing += ref_after[i] != cpu_after[i];
  // A particle within 1e-5 m of a cell face may land on either side; almost none do.
  EXPECT_LE(differing, 4);
}

TEST(BackendParityTest, CpuIsBitIdenticalAcrossThreadCounts) {
  std::map<uint32_t, std::array<float, 4>> baseline;
  for (int threads : {1, 2, 3, 5}) {
    std::unique_ptr<Simulation> sim = MakeSim(smoke::v1::BACKEND_CPU, threads);
    ASSERT_TRUE(sim->RunUntil(5.0).ok());
    const auto now = ById(sim->solver());
    if (baseline.empty()) {
      baseline = now;
      ASSERT_GT(baseline.size(), 5'000u);
      continue;
    }
    EXPECT_TRUE(now == baseline) << threads << " threads";
  }
}

TEST(BackendParityTest, ProfilesAndLayerHeightAgreeOverARun) {
  std::unique_ptr<Simulation> ref = MakeSim(smoke::v1::BACKEND_REFERENCE, 1);
  std::unique_ptr<Simulation> cpu = MakeSim(smoke::v1::BACKEND_CPU, 2);
  for (double t : {5.0, 10.0, 15.0}) {
    ASSERT_TRUE(ref->RunUntil(t).ok());
    ASSERT_TRUE(cpu->RunUntil(t).ok());
    smoke::testing::ExpectSameAggregates(*ref, *cpu);
  }
}

}  // namespace
}  // namespace smoke::sim
