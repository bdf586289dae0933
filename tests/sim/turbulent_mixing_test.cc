// The turbulent kick against the cell-scale striping of over-dense smoke (docs/model.md,
// "Turbulent mixing"): a closed box filled uniformly at 2 rho0 stays uniform with the default
// diffusivity, and without the kick the rows next to floor and ceiling pack.
#include <algorithm>
#include <memory>
#include <vector>

#include "gtest/gtest.h"
#include "rng/counter_rng.h"
#include "rng/turbulent_kick.h"
#include "server/sim/cell_map.h"
#include "server/sim/model_params.h"
#include "server/sim/particle_motion.h"
#include "server/sim/solver.h"
#include "server/sim/vertical_profile.h"
#include "tests/sim/sim_test_util.h"
#include "tests/support/status_matchers.h"

namespace smoke::sim {
namespace {

// The vertical profile of a 2 m box (0.125 m cells) filled uniformly at 2 rho0 with particles
// of heat `heat`, after 400 steps of the cpu backend.
std::vector<double> ProfileAfterMixing(double diffusivity_m2_per_s, float heat) {
  absl::StatusOr<CellMap> built = CellMap::Build(smoke::testing::MakeRoom(2.0, 2.0, 2.0, 0.125));
  EXPECT_TRUE(built.ok());
  const CellMap& cells = *built;
  ModelParams params;
  params.turbulent_diffusivity_m2_per_s = diffusivity_m2_per_s;
  std::unique_ptr<Solver> solver =
      *CreateSolver(smoke::v1::BACKEND_CPU, cells, params, SolverOptions(2));
  ParticleSet p;
  const int n = 16 * 16 * 16 * 16;
  for (int i = 0; i < n; ++i) {
    const auto id = static_cast<uint32_t>(i);
    p.push_back(2.0f * rng::UnitFloat(rng::CounterHash(7, 0, 0, 3 * id)),
                2.0f * rng::UnitFloat(rng::CounterHash(7, 0, 0, 3 * id + 1)),
                2.0f * rng::UnitFloat(rng::CounterHash(7, 0, 0, 3 * id + 2)), heat, id);
  }
  EXPECT_TRUE(solver->SetParticles(p).ok());
  for (int step = 0; step < 400; ++step) EXPECT_TRUE(solver->Step({}).ok());
  std::vector<uint32_t> counts;
  EXPECT_TRUE(solver->ReadDensity(&counts).ok());
  return VerticalProfile(cells, counts);
}

// The codec predicts the kick from its integer form (rng/turbulent_kick.h); it must be the very
// float the solvers add.
TEST(TurbulentMixingTest, TheKicksIntegerFormIsTheSolversKickExactly) {
  const float amplitude = ModelParams{}.TurbulentKickFloatM();
  for (uint64_t seed : {uint64_t{1}, uint64_t{0xdeadbeefcafe}}) {
    for (uint64_t step = 0; step < 40; step += 3) {
      for (uint32_t id = 0; id < 2000; id += 7) {
        float d[3] = {0.0f, 0.0f, 0.0f};
        const uint32_t prefix = rng::KickPrefix(seed, step);
        AddTurbulentKick(prefix, id, amplitude, d);
        for (uint32_t a = 0; a < 3; ++a) {
          const float units = static_cast<float>(rng::KickUnits(prefix, id, a));
          ASSERT_EQ(d[a], amplitude * (units / static_cast<float>(rng::kKickUnitsPerAmplitude)))
              << "seed " << seed << " step " << step << " id " << id << " axis " << a;
          // The stream the GPU shader draws (shaders/sim/counter_rng.glsl): the full hash of
          // (seed, step, kKickStream, 3 id + axis).
          const float u = rng::UnitFloat(
              rng::CounterHash(seed, static_cast<uint32_t>(step), rng::kKickStream, 3u * id + a));
          ASSERT_EQ(d[a], amplitude * (2.0f * u - 1.0f)) << "seed " << seed << " step " << step;
        }
      }
    }
  }
}

TEST(TurbulentMixingTest, UniformOverDenseSmokeStaysUniformWithTheDefaultKick) {
  for (const float heat : {0.0f, 1.0f}) {
    const std::vector<double> rows = ProfileAfterMixing(kDefaultTurbulentDiffusivityM2PerS, heat);
    const auto [lo, hi] = std::minmax_element(rows.begin(), rows.end());
    EXPECT_GT(*lo, 16.0 * 0.85) << "heat " << heat;
    EXPECT_LT(*hi, 16.0 * 1.15) << "heat " << heat;
  }
}

TEST(TurbulentMixingTest, WithoutTheKickTheRowsNextToTheWallsPack) {
  const std::vector<double> rows = ProfileAfterMixing(0.0, 0.0f);
  // The second row from the floor and from the ceiling hold far more than the mean.
  EXPECT_GT(rows[1], 16.0 * 1.3);
  EXPECT_GT(rows[rows.size() - 2], 16.0 * 1.2);
}

}  // namespace
}  // namespace smoke::sim
