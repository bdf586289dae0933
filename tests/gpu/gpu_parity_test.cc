// The GPU solver against the CPU backends.
//
// Tolerances. The GPU evaluates the reference solver's formula in the same order, in float; but
// GLSL compilers may contract a*b+c into FMAs, and GLSL's exp and division are not libm's to
// the last bit. So one step from identical state agrees to float rounding of the displacement
// (|d| < 0.21 m, float epsilon 1.2e-7: about 1e-7 m; 1e-5 m is the bound) for all but the odd
// particle whose rounding decides a sub-step count or a cell crossing; there the two may differ
// by up to one sub-step (< one cell), so up to 0.1 % of the particles may exceed 1e-5 m and all
// stay within 0.1 m (one cell). Heat agrees to 1e-6 (relative rounding of exp). The grids then
// differ in a handful of cells. Over a run the trajectories decorrelate particle by particle
// (as between reference and cpu, tests/sim/backend_parity_test.cc), so only aggregates are
// compared, with the same bounds as the cpu-reference test: the vertical profile within 15 % of
// its peak, the layer height within two cells.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include "gtest/gtest.h"
#include "server/backends/backend_factory.h"
#include "server/gpu/gpu_solver.h"
#include "server/sim/simulation.h"
#include "server/sim/vertical_profile.h"
#include "tests/gpu/gpu_test_env.h"
#include "tests/sim/sim_test_util.h"
#include "tests/support/aggregate_parity.h"
#include "tests/support/status_matchers.h"

namespace smoke::sim {
namespace {

std::unique_ptr<Simulation> MakeSim(smoke::v1::Scenario scenario, smoke::v1::Backend backend) {
  scenario.mutable_settings()->set_backend(backend);
  SolverOptions options(2);
  options.factory = backends::AnySolverFactory();
  absl::StatusOr<std::unique_ptr<Simulation>> sim = Simulation::Create(scenario, options);
  EXPECT_TRUE(sim.ok()) << sim.status();
  return sim.ok() ? *std::move(sim) : nullptr;
}

std::map<uint32_t, std::array<float, 4>> ById(const Solver& solver) {
  ParticleSet p;
  EXPECT_TRUE(solver.ReadParticles(&p).ok());
  std::map<uint32_t, std::array<float, 4>> out;
  for (size_t i = 0; i < p.size(); ++i) out[p.id[i]] = {p.x[i], p.y[i], p.z[i], p.heat[i]};
  return out;
}

struct ModelCase {
  std::string name;
  int sample_levels;
  smoke::v1::WallMode wall_mode;
  smoke::v1::BiasMode bias_mode;
};

class GpuOneStepParityTest : public ::testing::TestWithParam<ModelCase> {};

// Runs the reference to a realistic state (plume, ceiling layer, outflow where there is a
// vent), loads it into both solvers, steps each once and compares within the stated tolerances.
// The compression flow is off: the reference ran to that state and the GPU did not, so their
// cell maps would carry different flows (SolverSuite checks the flow on every backend).
void ExpectOneStepParity(smoke::v1::Scenario s, const std::string& name, bool expect_exits) {
  s.mutable_settings()->set_compression_relaxation_s(0.0);
  std::unique_ptr<Simulation> ref = MakeSim(s, smoke::v1::BACKEND_REFERENCE);
  std::unique_ptr<Simulation> gpu = MakeSim(s, smoke::v1::BACKEND_GPU);
  ASSERT_NE(ref, nullptr);
  ASSERT_NE(gpu, nullptr);
  ASSERT_EQ(gpu->solver().name(), "gpu");
  ASSERT_TRUE(ref->RunUntil(4.0).ok());  // a realistic state: plume, ceiling layer, outflow
  ParticleSet state;
  ASSERT_TRUE(ref->solver().ReadParticles(&state).ok());
  ASSERT_GT(state.size(), 3'000u);

  ASSERT_TRUE(gpu->solver().SetParticles(state).ok());
  ASSERT_TRUE(ref->solver().SetParticles(state).ok());
  std::vector<uint32_t> ref_before, gpu_before;
  ASSERT_TRUE(ref->solver().ReadDensity(&ref_before).ok());
  ASSERT_TRUE(gpu->solver().ReadDensity(&gpu_before).ok());
  EXPECT_EQ(ref_before, gpu_before);  // the same cell for every particle: integer counts agree

  ASSERT_TRUE(ref->solver().Step({}).ok());
  ASSERT_TRUE(gpu->solver().Step({}).ok());
  if (expect_exits) {
    EXPECT_GT(ref->solver().exited(), 0);
  }
  EXPECT_NEAR(static_cast<double>(gpu->solver().exited()),
              static_cast<double>(ref->solver().exited()), 2.0);
  const auto a = ById(ref->solver());
  const auto b = ById(gpu->solver());
  EXPECT_NEAR(static_cast<double>(a.size()), static_cast<double>(b.size()), 2.0);
  float worst = 0.0f;
  float worst_heat = 0.0f;
  size_t beyond = 0;
  size_t common = 0;
  for (const auto& [id, pa] : a) {
    const auto it = b.find(id);
    if (it == b.end()) continue;
    ++common;
    float d = 0.0f;
    for (int c = 0; c < 3; ++c) d = std::max(d, std::fabs(pa[c] - it->second[c]));
    worst = std::max(worst, d);
    beyond += d > 1e-5f;
    worst_heat = std::max(worst_heat, std::fabs(pa[3] - it->second[3]));
  }
  EXPECT_GE(common + 2, a.size());
  EXPECT_LE(beyond, a.size() / 1000) << "worst " << worst << " m";
  EXPECT_LT(worst, 0.1f);
  EXPECT_LT(worst_heat, 1e-6f);
  std::vector<uint32_t> ref_after, gpu_after;
  ASSERT_TRUE(ref->solver().ReadDensity(&ref_after).ok());
  ASSERT_TRUE(gpu->solver().ReadDensity(&gpu_after).ok());
  int64_t differing = 0;
  for (size_t i = 0; i < ref_after.size(); ++i) differing += ref_after[i] != gpu_after[i];
  EXPECT_LE(differing, 8);
  std::printf("one-step parity (%s): %zu particles, worst %.3g m, %zu beyond 1e-5 m, heat %.3g, "
              "%lld cells differ\n",
              name.c_str(), a.size(), static_cast<double>(worst), beyond,
              static_cast<double>(worst_heat), static_cast<long long>(differing));
}

TEST_P(GpuOneStepParityTest, OneStepFromIdenticalStateAgreesWithTheReference) {
  SMOKE_SKIP_IF_GPU_TESTS_OFF();
  smoke::v1::Scenario s = smoke::testing::SmallFireScenario(smoke::v1::BACKEND_REFERENCE);
  // A vent over the plume, so that particles leave in the compared step.
  smoke::testing::AddOpening(s.mutable_room(), "vent", smoke::v1::WALL_CEILING, 0.7, 1.3, 0.7,
                             1.3, true);
  s.mutable_settings()->set_sample_levels(GetParam().sample_levels);
  s.mutable_settings()->set_wall_mode(GetParam().wall_mode);
  s.mutable_settings()->set_bias_mode(GetParam().bias_mode);
  // With one sample level the smoke is slower and may not reach the vent yet.
  ExpectOneStepParity(s, GetParam().name, GetParam().sample_levels > 1);
}

INSTANTIATE_TEST_SUITE_P(
    ModelVariants, GpuOneStepParityTest,
    ::testing::Values(
        ModelCase{"buoyant_bias", 3, smoke::v1::WALL_MODE_MIRROR, smoke::v1::BIAS_MODE_BUOYANT},
        ModelCase{"no_flux_walls", 3, smoke::v1::WALL_MODE_NO_FLUX, smoke::v1::BIAS_MODE_BUOYANT},
        ModelCase{"saturated_walls_multiply_bias", 3, smoke::v1::WALL_MODE_SATURATED,
                  smoke::v1::BIAS_MODE_MULTIPLY},
        ModelCase{"one_sample_level", 1, smoke::v1::WALL_MODE_NO_FLUX,
                  smoke::v1::BIAS_MODE_BUOYANT},
        ModelCase{"two_sample_levels", 2, smoke::v1::WALL_MODE_SATURATED,
                  smoke::v1::BIAS_MODE_BUOYANT},
        ModelCase{"relative_bias", 2, smoke::v1::WALL_MODE_MIRROR,
                  smoke::v1::BIAS_MODE_RELATIVE}),
    [](const ::testing::TestParamInfo<ModelCase>& param_info) { return param_info.param.name; });

// The update's variants by cell map: a room with no interior solid cell decides "solid" from
// coordinates alone (SMOKE_HAS_OBSTACLES 0), one with an obstacle reads the cell types; with a
// vent or closed (SMOKE_HAS_OPENINGS).
struct RoomCase {
  std::string name;
  bool obstacle;
  bool vent;
};

class GpuRoomVariantParityTest : public ::testing::TestWithParam<RoomCase> {};

TEST_P(GpuRoomVariantParityTest, OneStepFromIdenticalStateAgreesWithTheReference) {
  SMOKE_SKIP_IF_GPU_TESTS_OFF();
  smoke::v1::Scenario s = smoke::testing::SmallFireScenario(smoke::v1::BACKEND_REFERENCE);
  if (GetParam().vent) {
    smoke::testing::AddOpening(s.mutable_room(), "vent", smoke::v1::WALL_CEILING, 0.7, 1.3, 0.7,
                               1.3, true);
  }
  if (GetParam().obstacle) {  // a shelf in the plume, and a block on the floor beside the fire
    smoke::v1::Box* shelf = s.mutable_room()->add_obstacles();
    shelf->mutable_min_m()->set_x(0.6);
    shelf->mutable_min_m()->set_y(0.8);
    shelf->mutable_min_m()->set_z(0.8);
    shelf->mutable_max_m()->set_x(1.2);
    shelf->mutable_max_m()->set_y(0.9);
    shelf->mutable_max_m()->set_z(1.6);
    smoke::v1::Box* block = s.mutable_room()->add_obstacles();
    block->mutable_min_m()->set_x(1.3);
    block->mutable_max_m()->set_x(1.6);
    block->mutable_max_m()->set_y(0.4);
    block->mutable_min_m()->set_z(0.7);
    block->mutable_max_m()->set_z(1.3);
  }
  ExpectOneStepParity(s, GetParam().name, GetParam().vent);
}

INSTANTIATE_TEST_SUITE_P(
    CellMapVariants, GpuRoomVariantParityTest,
    ::testing::Values(RoomCase{"no_obstacles_vent", false, true},
                      RoomCase{"obstacles_vent", true, true},
                      RoomCase{"no_obstacles_closed", false, false},
                      RoomCase{"obstacles_closed", true, false}),
    [](const ::testing::TestParamInfo<RoomCase>& param_info) { return param_info.param.name; });

// Births placed on the GPU (emit.comp) equal the Emitter's on the host bit for bit: positions,
// heat and ids, for several fires, one of them unlit (its stream index is skipped), one
// overhanging the wall and one overhanging an obstacle (both partly through the centre
// fallback), one above the floor layer. With speed 0 and no heat decay the update leaves every
// particle where it was born, and with no opening the GPU keeps birth order.
TEST(GpuEmissionTest, BirthsPlacedOnTheGpuEqualTheEmittersBitForBit) {
  SMOKE_SKIP_IF_GPU_TESTS_OFF();
  smoke::v1::Scenario s;
  *s.mutable_room() = smoke::testing::MakeRoom(2.0, 1.5, 2.0, 0.1);
  smoke::v1::Box* block = s.mutable_room()->add_obstacles();
  block->mutable_min_m()->set_x(1.3);
  block->mutable_max_m()->set_x(1.6);
  block->mutable_max_m()->set_y(0.3);
  block->mutable_min_m()->set_z(0.2);
  block->mutable_max_m()->set_z(0.6);
  smoke::testing::AddFire(&s, "centre", 1.0, 0.0, 1.0, 0.25, 1500.0, true);
  smoke::testing::AddFire(&s, "unlit", 0.5, 0.0, 0.5, 0.04, 900.0, false);
  smoke::testing::AddFire(&s, "by_the_wall", 0.05, 0.0, 1.0, 0.36, 800.0, true);
  smoke::testing::AddFire(&s, "by_the_block", 1.2, 0.0, 0.4, 0.16, 610.0, true);
  smoke::testing::AddFire(&s, "raised", 0.6, 0.35, 1.5, 0.09, 333.0, true);
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap cells, CellMap::Build(s.room()));
  ModelParams params;
  params.seed = 0x1234567890abcdefu;  // both halves of the seed matter
  params.speed_scale_m_per_s = 0.0;
  params.turbulent_diffusivity_m2_per_s = 0.0;  // births stay where they were placed
  params.heat_decay_s = std::numeric_limits<double>::infinity();
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<gpu::GpuSolver> solver,
                             gpu::GpuSolver::Create(cells, params));
  Emitter on_gpu(cells, params.seed, s.fires());
  Emitter on_host(cells, params.seed, s.fires());
  EmissionPlan plan;
  ParticleSet expected, births;
  for (uint64_t step = 0; step < 12; ++step) {
    const int64_t room_left = step == 7 ? 100 : 1'000'000;  // one step at the budget
    on_gpu.Plan(step, params.dt_s, room_left, &plan);
    ASSERT_TRUE(solver->Step(plan).ok());
    on_host.Emit(step, params.dt_s, room_left, &births);
    expected.Append(births);
  }
  EXPECT_EQ(on_gpu.emitted(), on_host.emitted());
  EXPECT_EQ(on_gpu.refused(), on_host.refused());
  ParticleSet got;
  ASSERT_TRUE(solver->ReadParticles(&got).ok());
  ASSERT_EQ(got.size(), expected.size());
  size_t fallbacks = 0;
  for (size_t i = 0; i < expected.size(); ++i) {
    ASSERT_EQ(got.x[i], expected.x[i]) << "particle " << i;
    ASSERT_EQ(got.y[i], expected.y[i]) << "particle " << i;
    ASSERT_EQ(got.z[i], expected.z[i]) << "particle " << i;
    ASSERT_EQ(got.heat[i], 1.0f) << "particle " << i;
    ASSERT_EQ(got.id[i], expected.id[i]) << "particle " << i;
    ASSERT_EQ(got.id[i], i);
    fallbacks += (expected.x[i] == 0.05f || expected.x[i] == 1.2f) &&
                 (expected.z[i] == 1.0f || expected.z[i] == 0.4f);
  }
  EXPECT_GT(fallbacks, 10u);  // the centre fallback was taken
  EXPECT_GT(expected.size(), 1500u);
}

TEST(GpuAggregateParityTest, ProfilesAndLayerHeightAgreeWithTheCpuBackendOverARun) {
  SMOKE_SKIP_IF_GPU_TESTS_OFF();
  const smoke::v1::Scenario s = smoke::testing::SmallFireScenario(smoke::v1::BACKEND_CPU);
  std::unique_ptr<Simulation> cpu = MakeSim(s, smoke::v1::BACKEND_CPU);
  std::unique_ptr<Simulation> gpu = MakeSim(s, smoke::v1::BACKEND_GPU);
  ASSERT_NE(cpu, nullptr);
  ASSERT_NE(gpu, nullptr);
  for (double t : {5.0, 10.0, 15.0}) {
    ASSERT_TRUE(cpu->RunUntil(t).ok());
    ASSERT_TRUE(gpu->RunUntil(t).ok());
    smoke::testing::ExpectSameAggregates(*cpu, *gpu);
    EXPECT_EQ(gpu->counters().alive, gpu->counters().emitted);  // closed room: nobody leaves
  }
}

TEST(GpuReadbackTest, RegionsAndDownsampledGridsSumTheFullGrid) {
  SMOKE_SKIP_IF_GPU_TESTS_OFF();
  const smoke::v1::Scenario s = smoke::testing::SmallFireScenario(smoke::v1::BACKEND_GPU);
  SMOKE_ASSERT_OK_AND_ASSIGN(CellMap cells, CellMap::Build(s.room()));
  SMOKE_ASSERT_OK_AND_ASSIGN(ModelParams params, ModelParams::FromSettings(s.settings()));
  SMOKE_ASSERT_OK_AND_ASSIGN(std::unique_ptr<gpu::GpuSolver> solver,
                             gpu::GpuSolver::Create(cells, params));
  Emitter emitter(cells, params.seed, s.fires());
  EmissionPlan births;
  for (uint64_t step = 0; step < 40; ++step) {
    emitter.Plan(step, params.dt_s, params.particle_budget - solver->alive(), &births);
    ASSERT_TRUE(solver->Step(births).ok());
  }
  std::vector<uint32_t> full;
  ASSERT_TRUE(solver->ReadDensity(&full).ok());
  const int nx = cells.nx(), ny = cells.ny(), nz = cells.nz();
  auto at = [&](int i, int j, int k) { return full[static_cast<size_t>(i + nx * (j + ny * k))]; };

  gpu::DensityRegion box;  // a sub-box, factor 1: the same values
  box.lo[0] = 3, box.lo[1] = 0, box.lo[2] = 5;
  box.hi[0] = 15, box.hi[1] = 9, box.hi[2] = 11;
  std::vector<uint32_t> part;
  ASSERT_TRUE(solver->ReadDensityRegion(box, &part).ok());
  ASSERT_EQ(part.size(), 12u * 9u * 6u);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 12; ++i)
        ASSERT_EQ(part[static_cast<size_t>(i + 12 * (j + 9 * k))], at(i + 3, j, k + 5));

  gpu::DensityRegion coarse;  // the whole room in blocks of 4 (the last ones clipped)
  coarse.hi[0] = nx, coarse.hi[1] = ny, coarse.hi[2] = nz;
  coarse.factor = 4;
  std::vector<uint32_t> down;
  ASSERT_TRUE(solver->ReadDensityRegion(coarse, &down).ok());
  const int ox = (nx + 3) / 4, oy = (ny + 3) / 4, oz = (nz + 3) / 4;
  ASSERT_EQ(down.size(), static_cast<size_t>(ox * oy * oz));
  for (int k = 0; k < oz; ++k) {
    for (int j = 0; j < oy; ++j) {
      for (int i = 0; i < ox; ++i) {
        uint32_t sum = 0;
        for (int c = 4 * k; c < std::min(nz, 4 * k + 4); ++c)
          for (int b = 4 * j; b < std::min(ny, 4 * j + 4); ++b)
            for (int a = 4 * i; a < std::min(nx, 4 * i + 4); ++a) sum += at(a, b, c);
        ASSERT_EQ(down[static_cast<size_t>(i + ox * (j + oy * k))], sum) << i << " " << j << " " << k;
      }
    }
  }
  gpu::DensityRegion bad = coarse;
  bad.hi[1] = ny + 1;
  EXPECT_THAT(solver->ReadDensityRegion(bad, &down),
              smoke::testing::StatusIs(absl::StatusCode::kInvalidArgument, "axis 1"));
}

}  // namespace
}  // namespace smoke::sim
