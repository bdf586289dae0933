// The bodies of the solver suite (solver_suite.h): compiled into every test binary that
// instantiates it.
#include "tests/support/solver_suite.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "rng/counter_rng.h"
#include "server/sim/emission_plan.h"
#include "server/sim/emitter.h"
#include "server/sim/model_tables.h"
#include "server/sim/particle_motion.h"
#include "server/sim/sample_pattern.h"
#include "tests/sim/sim_test_util.h"
#include "tests/support/status_matchers.h"

namespace smoke::sim {
namespace {

using ::smoke::testing::AddOpening;
using ::smoke::testing::MakeRoom;
using ::smoke::testing::SolverSuite;
using ::smoke::testing::StatusIs;

// Fills interior cells [i0, i1) x [j0, j1) x [k0, k1) with `per_cell` particles each, placed by
// a counter hash inside each cell.
void Fill(const CellMap& cells, int i0, int i1, int j0, int j1, int k0, int k1, int per_cell,
          float heat, ParticleSet* out) {
  const float h = cells.cell_size_m();
  for (int k = k0; k < k1; ++k) {
    for (int j = j0; j < j1; ++j) {
      for (int i = i0; i < i1; ++i) {
        for (int n = 0; n < per_cell; ++n) {
          const auto id = static_cast<uint32_t>(out->size());
          out->push_back(
              (static_cast<float>(i) + 0.05f + 0.9f * rng::UnitFloat(rng::CounterHash(1, id, 0, 0))) * h,
              (static_cast<float>(j) + 0.05f + 0.9f * rng::UnitFloat(rng::CounterHash(1, id, 0, 1))) * h,
              (static_cast<float>(k) + 0.05f + 0.9f * rng::UnitFloat(rng::CounterHash(1, id, 0, 2))) * h,
              heat, id);
        }
      }
    }
  }
}

// Kick-free buoyant settings, then the same with relative buoyancy.
std::array<ModelParams, 2> BuoyantThenRelative() {
  ModelParams buoyant;
  buoyant.bias_mode = BiasMode::kBuoyant;
  buoyant.turbulent_diffusivity_m2_per_s = 0.0;
  ModelParams relative = buoyant;
  relative.bias_mode = BiasMode::kRelative;
  return {buoyant, relative};
}

// The height of particle `probe` after one step from `p` with each of `params`, stepped by
// `step(params, p)` (SolverSuite::StepOnce); NaN where the step failed or lost the probe.
template <typename Step>
std::array<float, 2> ProbeHeights(const Step& step, const std::array<ModelParams, 2>& params,
                                  const ParticleSet& p, uint32_t probe) {
  std::array<float, 2> y = {std::nanf(""), std::nanf("")};
  for (size_t run = 0; run < params.size(); ++run) {
    const std::optional<ParticleSet> stepped = step(params[run], p);
    if (!stepped.has_value()) continue;
    for (size_t i = 0; i < stepped->size(); ++i) {
      if (stepped->id[i] == probe) y[run] = stepped->y[i];
    }
  }
  return y;
}

// The positions of particles `probes` after one step from `p` on each of `maps`, stepped by
// `step(map, p)` (SolverSuite::StepOnce); a run that failed or lost a probe lacks its entry.
using Positions = std::map<uint32_t, std::array<float, 3>>;
template <typename Step>
std::array<Positions, 2> ProbePositions(const Step& step, const std::array<const CellMap*, 2>& maps,
                                        const ParticleSet& p, const std::vector<uint32_t>& probes) {
  std::array<Positions, 2> moved;
  for (size_t run = 0; run < maps.size(); ++run) {
    const std::optional<ParticleSet> stepped = step(*maps[run], p);
    if (!stepped.has_value()) continue;
    for (size_t i = 0; i < stepped->size(); ++i) {
      if (std::find(probes.begin(), probes.end(), stepped->id[i]) != probes.end()) {
        moved[run][stepped->id[i]] = {stepped->x[i], stepped->y[i], stepped->z[i]};
      }
    }
  }
  return moved;
}

void ExpectInvariants(const CellMap& cells, const Solver& solver, int64_t emitted) {
  ParticleSet p;
  ASSERT_TRUE(solver.ReadParticles(&p).ok());
  ASSERT_EQ(static_cast<int64_t>(p.size()), solver.alive());
  EXPECT_EQ(solver.alive() + solver.exited(), emitted);
  for (size_t i = 0; i < p.size(); ++i) {
    ASSERT_TRUE(std::isfinite(p.x[i]) && std::isfinite(p.y[i]) && std::isfinite(p.z[i]));
    ASSERT_TRUE(std::isfinite(p.heat[i]) && p.heat[i] >= 0.0f && p.heat[i] <= 1.0f);
    ASSERT_EQ(cells.TypeAt(p.x[i], p.y[i], p.z[i]), CellType::kFree)
        << "particle " << p.id[i] << " at " << p.x[i] << ", " << p.y[i] << ", " << p.z[i];
  }
  std::vector<uint32_t> counts;
  ASSERT_TRUE(solver.ReadDensity(&counts).ok());
  int64_t total = 0;
  for (uint32_t c : counts) total += c;
  EXPECT_EQ(total, solver.alive());
}

TEST_P(SolverSuite, ParticleBetweenDenseAndEmptyMovesTowardTheEmptySide) {
  const CellMap cells = Build(MakeRoom(2.0, 2.0, 2.0, 0.1));
  ModelParams params;
  params.rise_bias = 0.0;
  params.sink_bias = 0.0;
  params.turbulent_diffusivity_m2_per_s = 0.0;  // the sampled formula alone
  ParticleSet p;
  Fill(cells, 0, 10, 0, 20, 0, 20, 24, 0.0f, &p);
  const auto probe_id = static_cast<uint32_t>(p.size());
  p.push_back(1.05f, 1.05f, 1.05f, 0.0f, probe_id);
  const std::optional<ParticleSet> stepped = StepOnce(cells, params, p);
  ASSERT_TRUE(stepped.has_value());
  const ParticleSet& after = *stepped;
  for (size_t i = 0; i < after.size(); ++i) {
    if (after.id[i] != probe_id) continue;
    EXPECT_GT(after.x[i], 1.05f);
    EXPECT_NEAR(after.y[i], 1.05f, 1e-5f);
    EXPECT_NEAR(after.z[i], 1.05f, 1e-5f);
    return;
  }
  FAIL() << "probe particle lost";
}

TEST_P(SolverSuite, HotParticleInUniformSmokeRisesAndColdOneSinks) {
  const CellMap cells = Build(MakeRoom(2.0, 2.0, 2.0, 0.1));
  ModelParams params;
  params.sink_bias = 0.5;
  params.turbulent_diffusivity_m2_per_s = 0.0;  // the sampled formula alone
  ParticleSet p;
  Fill(cells, 0, 20, 0, 20, 0, 20, 4, 0.0f, &p);
  p.push_back(1.05f, 1.05f, 1.05f, 1.0f, 1'000'000);
  p.push_back(0.95f, 0.95f, 0.95f, 0.0f, 1'000'001);
  const std::optional<ParticleSet> stepped = StepOnce(cells, params, p);
  ASSERT_TRUE(stepped.has_value());
  const ParticleSet& after = *stepped;
  std::map<uint32_t, float> y;
  for (size_t i = 0; i < after.size(); ++i) y[after.id[i]] = after.y[i];
  EXPECT_GT(y.at(1'000'000), 1.05f + 0.01f);
  EXPECT_LT(y.at(1'000'001), 0.95f);
}

TEST_P(SolverSuite, CeilingJetCarriesHotSmokeOutwardAndLeavesColdSmoke) {
  // The same particles stepped once with and once without a ceiling jet: the hot particle's
  // move differs by exactly the jet's ((v dt) * flux) * heat, the cold one's not at all.
  const smoke::v1::Room room = MakeRoom(4.0, 3.0, 4.0, 0.25);
  const CellMap without = Build(room);
  CellMap with = Build(room);
  with.EnableCeilingJets();
  with.SetCeilingJets({{2.0, 2.0, 100.0, 3.0}}, 2.5);
  ModelParams params;
  params.turbulent_diffusivity_m2_per_s = 0.0;  // no kick, so the two runs see the same moves
  ParticleSet p;
  Fill(without, 0, 16, 11, 12, 0, 16, 4, 0.5f, &p);  // the top row at rho0
  const uint32_t hot = 1'000'000, cold = 1'000'001;
  p.push_back(3.1f, 2.9f, 2.05f, 1.0f, hot);   // cell (12, 11, 8), 1.1 m from the axis
  p.push_back(0.9f, 2.9f, 1.95f, 0.0f, cold);  // cell (3, 11, 7)
  const auto step = [&](const CellMap& m, const ParticleSet& q) { return StepOnce(m, params, q); };
  std::array<Positions, 2> moved = ProbePositions(step, {&without, &with}, p, {hot, cold});
  ASSERT_EQ(moved[0].size(), 2u);
  ASSERT_EQ(moved[1].size(), 2u);
  const float* v = with.CeilingJetVelocity(with.Index(12, 11, 8));
  const auto dt = static_cast<float>(params.dt_s);
  const float flux = CeilingJetFlux(5.0f, 1.0f / 4.0f);  // rho0 = 4, and the hot particle makes 5
  ASSERT_GT(v[0], 0.5f);  // outward, about 1 m/s
  EXPECT_NEAR(moved[1][hot][0] - moved[0][hot][0], v[0] * dt * flux, 1e-5f);
  EXPECT_NEAR(moved[1][hot][2] - moved[0][hot][2], v[1] * dt * flux, 1e-5f);
  EXPECT_EQ(moved[1][hot][1], moved[0][hot][1]);
  EXPECT_EQ(moved[1][cold], moved[0][cold]);
}

TEST_P(SolverSuite, VentFlowMovesEachParticleByItsCellsVelocityOnAllThreeAxes) {
  // The same particles stepped once with the door's vent flow off and once on: each particle's
  // move differs by its cell's v dt (CellMap::SetVentFlux), vertically too.
  smoke::v1::Room room = MakeRoom(4.0, 3.0, 4.0, 0.25);
  AddOpening(&room, "door", smoke::v1::WALL_X_MAX, 1.5, 2.5, 0.0, 2.0, true);
  CellMap without = Build(room);
  CellMap with = Build(room);
  for (CellMap* map : {&without, &with}) map->SetNeutralPlane(0, 1.0);
  with.SetVentFlux(1.0);
  ModelParams params;
  params.turbulent_diffusivity_m2_per_s = 0.0;  // no kick, so the two runs see the same moves
  ParticleSet p;
  Fill(without, 0, 16, 8, 12, 0, 16, 4, 0.5f, &p);  // a layer above 2 m at rho0
  const uint32_t low = 1'000'000, high = 1'000'001;
  p.push_back(3.6f, 0.6f, 2.1f, 0.5f, low);    // cell (14, 2, 8): below the plane, by the door
  p.push_back(3.4f, 1.6f, 2.1f, 0.5f, high);   // cell (13, 6, 8): in front of the open part
  const auto step = [&](const CellMap& m, const ParticleSet& q) { return StepOnce(m, params, q); };
  std::array<Positions, 2> moved = ProbePositions(step, {&without, &with}, p, {low, high});
  ASSERT_EQ(moved[0].size(), 2u);
  ASSERT_EQ(moved[1].size(), 2u);
  const auto dt = static_cast<float>(params.dt_s);
  const float* v_low = with.OutflowVelocity(with.Index(14, 2, 8));
  const float* v_high = with.OutflowVelocity(with.Index(13, 6, 8));
  ASSERT_GT(v_low[1], 0.05f);   // drawn up towards the open part
  ASSERT_GT(v_high[0], 0.1f);   // out through it
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(moved[1][low][a] - moved[0][low][a], v_low[a] * dt, 1e-5f) << "axis " << a;
    EXPECT_NEAR(moved[1][high][a] - moved[0][high][a], v_high[a] * dt, 1e-5f) << "axis " << a;
  }
}

TEST_P(SolverSuite, CompressionFlowSetBetweenStepsMovesTheNextStepByVDt) {
  // Two solvers on two maps with the compression flow enabled step the same particles once with
  // no flow; then one map gets a flow (no cell changes type, so only flow_version() moves) and
  // both step again: each particle's second move differs by its cell's v dt on all three axes.
  const smoke::v1::Room room = MakeRoom(2.0, 2.0, 2.0, 0.1);
  CellMap without = Build(room);
  CellMap with = Build(room);
  for (CellMap* map : {&without, &with}) map->EnableCompressionFlow();
  ModelParams params;
  params.turbulent_diffusivity_m2_per_s = 0.0;  // no kick, so the two runs see the same moves
  ParticleSet p;
  Fill(without, 5, 15, 5, 15, 5, 15, 2, 0.5f, &p);
  std::unique_ptr<Solver> a = Make(without, params);
  std::unique_ptr<Solver> b = Make(with, params);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  for (Solver* solver : {a.get(), b.get()}) {
    ASSERT_TRUE(solver->SetParticles(p).ok());
    ASSERT_TRUE(solver->Step({}).ok());
  }
  std::vector<float> flow(3 * static_cast<size_t>(with.padded_cells()), 0.0f);
  for (int64_t c = 0; c < with.padded_cells(); ++c) {
    if (with.Type(c) != CellType::kFree) continue;
    const CellCoord at = with.CoordOf(c);
    flow[3 * static_cast<size_t>(c)] = 0.02f * static_cast<float>(at.i % 3);
    flow[3 * static_cast<size_t>(c) + 1] = -0.03f;
    flow[3 * static_cast<size_t>(c) + 2] = 0.01f * static_cast<float>(at.k % 2);
  }
  const uint64_t version = with.version();
  with.SetCompressionFlow(flow);
  ASSERT_EQ(with.version(), version);
  ParticleSet before;
  ASSERT_TRUE(b->ReadParticles(&before).ok());
  std::map<uint32_t, std::array<float, 3>> expected_shift;
  const auto dt = static_cast<float>(params.dt_s);
  for (size_t i = 0; i < before.size(); ++i) {
    const float* v = with.OutflowVelocity(with.IndexOf(before.x[i], before.y[i], before.z[i]));
    expected_shift[before.id[i]] = {v[0] * dt, v[1] * dt, v[2] * dt};
  }
  ParticleSet after_a, after_b;
  ASSERT_TRUE(a->Step({}).ok());
  ASSERT_TRUE(b->Step({}).ok());
  ASSERT_TRUE(a->ReadParticles(&after_a).ok());
  ASSERT_TRUE(b->ReadParticles(&after_b).ok());
  ASSERT_EQ(after_a.size(), after_b.size());
  std::map<uint32_t, std::array<float, 3>> moved_a;
  for (size_t i = 0; i < after_a.size(); ++i) {
    moved_a[after_a.id[i]] = {after_a.x[i], after_a.y[i], after_a.z[i]};
  }
  int checked = 0;
  for (size_t i = 0; i < after_b.size(); ++i) {
    const std::array<float, 3>& other = moved_a.at(after_b.id[i]);
    const std::array<float, 3>& shift = expected_shift.at(after_b.id[i]);
    const float got[3] = {after_b.x[i], after_b.y[i], after_b.z[i]};
    for (int axis = 0; axis < 3; ++axis) {
      ASSERT_NEAR(got[axis] - other[axis], shift[axis], 1e-5f)
          << "particle " << after_b.id[i] << " axis " << axis;
    }
    ++checked;
  }
  EXPECT_GT(checked, 1000);
}

TEST_P(SolverSuite, RelativeBuoyancyWeighsTheHeatAgainstTheWarmthOfEachSampledCell) {
  // A thin hot layer (2 particles per cell at heat 1, warmth 2 / rho0 = 0.5) over clear air, and
  // one particle in its bottom row. Its samples upward read the layer, downward clear air, so
  // with relative buoyancy only the upward ones change: their bias takes h - 0.5 instead of h.
  // The two runs' vertical moves differ by exactly that, for a hot and for a cold particle.
  const CellMap cells = Build(MakeRoom(2.0, 2.0, 2.0, 0.1));
  const std::array<ModelParams, 2> params = BuoyantThenRelative();
  const ModelParams& buoyant = params[0];
  const ModelParams& relative = params[1];
  const auto step = [&](const ModelParams& m, const ParticleSet& q) { return StepOnce(cells, m, q); };
  for (const float heat : {1.0f, 0.0f}) {
    ParticleSet p;
    Fill(cells, 0, 20, 10, 20, 0, 20, 2, 1.0f, &p);
    const uint32_t probe = 1'000'000;
    p.push_back(1.05f, 1.05f, 1.05f, heat, probe);  // cell (10, 10, 10), the layer's bottom row
    const std::array<float, 2> y = ProbeHeights(step, params, p, probe);
    ASSERT_FALSE(std::isnan(y[0]) || std::isnan(y[1]));
    // What the formula gives: the samples' f (2 per cell at and above the probe's row, 0 below),
    // the normaliser, and the upward samples' bias less 0.5 x slope.
    const ModelTables tables = ModelTables::Build(relative);
    const auto& pattern = SamplePattern();
    const float warmth = tables.Warmth(2 * ModelTables::HeatUnits(1.0f), 2);
    ASSERT_FLOAT_EQ(warmth, 0.5f);
    double den = 0.0;
    double change = 0.0;
    for (int j = 0; j < tables.sample_count; ++j) {
      const float f = tables.F(pattern[j].dy < 0 ? 0 : 2);
      den += static_cast<double>(std::fabs(f));
      if (pattern[j].dy > 0) {
        change -= static_cast<double>(pattern[j].dy * f * warmth * tables.attract_slope[j]);
      }
    }
    const double expected = change / den * buoyant.speed_scale_m_per_s * buoyant.dt_s;
    EXPECT_LT(expected, -1e-3) << "the layer draws a particle up less when it is as warm as it";
    EXPECT_NEAR(y[1] - y[0], expected, 1e-5) << "heat " << heat;
  }
}

TEST_P(SolverSuite, RelativeBuoyancyRisesAgainstTheCoolerOfTheSampledCellAndItsLayer) {
  // A hot column (2 particles per cell at heat 1) wider than the samples reach, in clear air:
  // every cell a probe inside it samples is as warm as the column (0.5), but the cell layers
  // they lie in hold 98 particles over 400 free cells, a mean warmth of 98 / 1600. The gas a
  // sample would displace is the cooler of the two, so the column still rises against the clear
  // air round it: the moves differ from buoyant ones by the layer warmth, not the cell warmth.
  const CellMap cells = Build(MakeRoom(2.0, 2.0, 2.0, 0.1));
  const std::array<ModelParams, 2> params = BuoyantThenRelative();
  ParticleSet p;
  Fill(cells, 7, 14, 4, 17, 7, 14, 2, 1.0f, &p);
  const uint32_t probe = 1'000'000;
  p.push_back(1.05f, 1.05f, 1.05f, 1.0f, probe);  // cell (10, 10, 10), the column's axis
  const float y0 = 1.05f;
  const std::array<float, 2> y = ProbeHeights(
      [&](const ModelParams& m, const ParticleSet& q) { return StepOnce(cells, m, q); }, params, p,
      probe);
  ASSERT_FALSE(std::isnan(y[0]) || std::isnan(y[1]));
  const ModelTables tables = ModelTables::Build(params[1]);
  const uint32_t per_layer = 7 * 7 * 2;
  const float layer = tables.RowWarmth(per_layer * ModelTables::RowHeatUnits(1.0f), per_layer, 400);
  ASSERT_FLOAT_EQ(layer, 98.0f / 1600.0f);
  ASSERT_FLOAT_EQ(tables.Warmth(2 * ModelTables::HeatUnits(1.0f), 2), 0.5f);
  const auto& pattern = SamplePattern();
  const float f = tables.F(2);
  double den = 0.0;
  double change = 0.0;
  for (int j = 0; j < tables.sample_count; ++j) {
    den += static_cast<double>(std::fabs(f));
    change -= static_cast<double>(pattern[j].dy * f * layer * tables.attract_slope[j]);
  }
  const double u_dt = params[0].speed_scale_m_per_s * params[0].dt_s;
  EXPECT_NEAR(y[1] - y[0], change / den * u_dt, 1e-5);
  // So the hot column keeps most of its rise (with the cell warmth alone it would keep
  // 1 - 0.5 of it).
  EXPECT_GT(y[1] - y0, 0.8f * (y[0] - y0));
  EXPECT_GT(y[0] - y0, 1e-3f);
}

TEST_P(SolverSuite, TurbulentKicksHaveTheDiffusionVarianceAndNoDrift) {
  // Particles at exactly rho0 everywhere feel no sampled force (f = 0), so one step moves them
  // by the kick alone: per axis uniform in [-a, a], a = sqrt(3) sqrt(2 D dt), mean 0, variance
  // 2 D dt.
  const CellMap cells = Build(MakeRoom(2.0, 2.0, 2.0, 0.1));
  ModelParams params;
  params.turbulent_diffusivity_m2_per_s = 0.01;
  ParticleSet p;
  Fill(cells, 0, 20, 0, 20, 0, 20, 8, 0.5f, &p);
  std::map<uint32_t, std::array<float, 3>> before;
  for (size_t i = 0; i < p.size(); ++i) before[p.id[i]] = {p.x[i], p.y[i], p.z[i]};
  const std::optional<ParticleSet> stepped = StepOnce(cells, params, p);
  ASSERT_TRUE(stepped.has_value());
  const ParticleSet& after = *stepped;
  const double a = params.TurbulentKickM();
  double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
  int64_t n = 0;
  for (size_t i = 0; i < after.size(); ++i) {
    const std::array<float, 3>& b = before.at(after.id[i]);
    // Skip the cells next to a wall, where the sampled field is not zero.
    if (b[0] < 0.3f || b[0] > 1.7f || b[1] < 0.3f || b[1] > 1.7f || b[2] < 0.3f || b[2] > 1.7f) {
      continue;
    }
    const double d[3] = {after.x[i] - b[0], after.y[i] - b[1], after.z[i] - b[2]};
    for (int c = 0; c < 3; ++c) {
      EXPECT_LE(std::fabs(d[c]), a * 1.0001) << "axis " << c;
      sum[c] += d[c];
      sq[c] += d[c] * d[c];
    }
    ++n;
  }
  ASSERT_GT(n, 10'000);
  const double variance = 2.0 * params.turbulent_diffusivity_m2_per_s * params.dt_s;
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(sum[c] / n, 0.0, 0.05 * a) << "axis " << c;
    EXPECT_NEAR(sq[c] / n, variance, 0.1 * variance) << "axis " << c;
  }
}

TEST_P(SolverSuite, FastParticlesNeverTunnelThroughAOneCellWall) {
  smoke::v1::Room room = MakeRoom(2.0, 1.0, 1.0, 0.1);
  smoke::v1::Box* wall = room.add_obstacles();
  wall->mutable_min_m()->set_x(1.0);
  wall->mutable_max_m()->set_x(1.1);
  wall->mutable_max_m()->set_y(1.0);
  wall->mutable_max_m()->set_z(1.0);
  const CellMap cells = Build(room);
  ModelParams params;
  params.speed_scale_m_per_s = 6.0;  // up to ten cells per step: sub-steps must catch the wall
  ParticleSet p;
  Fill(cells, 0, 10, 0, 10, 0, 10, 20, 1.0f, &p);
  std::unique_ptr<Solver> solver = Make(cells, params);
  ASSERT_NE(solver, nullptr);
  ASSERT_TRUE(solver->SetParticles(p).ok());
  for (int step = 0; step < 100; ++step) {
    ASSERT_TRUE(solver->Step({}).ok());
    ParticleSet now;
    ASSERT_TRUE(solver->ReadParticles(&now).ok());
    ASSERT_EQ(now.size(), p.size());
    for (size_t i = 0; i < now.size(); ++i) ASSERT_LT(now.x[i], 1.0f) << "step " << step;
  }
  ExpectInvariants(cells, *solver, static_cast<int64_t>(p.size()));
}

TEST_P(SolverSuite, InvariantsHoldEveryStepOfALongRunWithAFireAndAnOpenDoor) {
  smoke::v1::Scenario s = smoke::testing::SmallFireScenario(smoke::v1::BACKEND_CPU);
  AddOpening(s.mutable_room(), "door", smoke::v1::WALL_X_MAX, 0.8, 1.2, 0.0, 1.0, true);
  smoke::v1::Box* shelf = s.mutable_room()->add_obstacles();
  shelf->mutable_min_m()->set_x(0.2);
  shelf->mutable_min_m()->set_y(0.9);
  shelf->mutable_min_m()->set_z(0.2);
  shelf->mutable_max_m()->set_x(0.8);
  shelf->mutable_max_m()->set_y(1.0);
  shelf->mutable_max_m()->set_z(1.8);
  const CellMap cells = Build(s.room());
  SMOKE_ASSERT_OK_AND_ASSIGN(ModelParams params, ModelParams::FromSettings(s.settings()));
  std::unique_ptr<Solver> solver = Make(cells, params);
  ASSERT_NE(solver, nullptr);
  Emitter emitter(cells, params.seed, s.fires());
  EmissionPlan births;
  for (uint64_t step = 0; step < 400; ++step) {  // 20 s
    emitter.Plan(step, params.dt_s, params.particle_budget - solver->alive(), &births);
    ASSERT_TRUE(solver->Step(births).ok());
    ExpectInvariants(cells, *solver, emitter.emitted());
  }
  EXPECT_GT(solver->exited(), 0);
  EXPECT_GT(solver->alive(), 1000);
}

TEST_P(SolverSuite, SameInputsGiveBitIdenticalParticles) {
  const smoke::v1::Scenario s = smoke::testing::SmallFireScenario(smoke::v1::BACKEND_CPU);
  const CellMap cells = Build(s.room());
  SMOKE_ASSERT_OK_AND_ASSIGN(ModelParams params, ModelParams::FromSettings(s.settings()));
  ParticleSet result[2];
  for (ParticleSet& out : result) {
    std::unique_ptr<Solver> solver = Make(cells, params);
    ASSERT_NE(solver, nullptr);
    Emitter emitter(cells, params.seed, s.fires());
    EmissionPlan births;
    for (uint64_t step = 0; step < 100; ++step) {
      emitter.Plan(step, params.dt_s, params.particle_budget - solver->alive(), &births);
      ASSERT_TRUE(solver->Step(births).ok());
    }
    ASSERT_TRUE(solver->ReadParticles(&out).ok());
  }
  EXPECT_EQ(result[0].x, result[1].x);
  EXPECT_EQ(result[0].y, result[1].y);
  EXPECT_EQ(result[0].z, result[1].z);
  EXPECT_EQ(result[0].heat, result[1].heat);
  EXPECT_EQ(result[0].id, result[1].id);
}

TEST_P(SolverSuite, ParticlesLeaveThroughAnOpenOpeningOnly) {
  smoke::v1::Room room = MakeRoom(1.0, 1.0, 1.0, 0.1);
  AddOpening(&room, "window", smoke::v1::WALL_X_MAX, 0.0, 1.0, 0.0, 1.0, false);
  absl::StatusOr<CellMap> built = CellMap::Build(room);
  ASSERT_TRUE(built.ok());
  CellMap& cells = *built;
  ParticleSet p;
  Fill(cells, 0, 10, 0, 10, 0, 10, 16, 0.5f, &p);
  std::unique_ptr<Solver> solver = Make(cells, ModelParams{});
  ASSERT_NE(solver, nullptr);
  ASSERT_TRUE(solver->SetParticles(p).ok());
  for (int step = 0; step < 20; ++step) ASSERT_TRUE(solver->Step({}).ok());
  EXPECT_EQ(solver->exited(), 0);
  ASSERT_TRUE(cells.SetOpening("window", true).ok());
  for (int step = 0; step < 20; ++step) ASSERT_TRUE(solver->Step({}).ok());
  EXPECT_GT(solver->exited(), 100);
  ExpectInvariants(cells, *solver, static_cast<int64_t>(p.size()));
  // Closed again: no more exits, and the exit count stays.
  const int64_t exited = solver->exited();
  ASSERT_TRUE(cells.SetOpening("window", false).ok());
  for (int step = 0; step < 5; ++step) ASSERT_TRUE(solver->Step({}).ok());
  EXPECT_EQ(solver->exited(), exited);
  ExpectInvariants(cells, *solver, static_cast<int64_t>(p.size()));
}

TEST_P(SolverSuite, EmptyRoomStepsToNothing) {
  const CellMap cells = Build(MakeRoom(1.0, 1.0, 1.0, 0.1));
  std::unique_ptr<Solver> solver = Make(cells, ModelParams{});
  ASSERT_NE(solver, nullptr);
  for (int step = 0; step < 3; ++step) ASSERT_TRUE(solver->Step({}).ok());
  EXPECT_EQ(solver->alive(), 0);
  std::vector<uint32_t> counts;
  ASSERT_TRUE(solver->ReadDensity(&counts).ok());
  EXPECT_EQ(counts.size(), 1000u);
  EXPECT_TRUE(std::all_of(counts.begin(), counts.end(), [](uint32_t c) { return c == 0; }));
}

TEST_P(SolverSuite, SetParticlesRejectsParticlesInWallsAndRaggedArrays) {
  const CellMap cells = Build(MakeRoom(1.0, 1.0, 1.0, 0.1));
  std::unique_ptr<Solver> solver = Make(cells, ModelParams{});
  ASSERT_NE(solver, nullptr);
  ParticleSet p;
  p.push_back(0.5f, 0.5f, 0.5f, 1.0f, 0);
  p.push_back(0.5f, 1.05f, 0.5f, 1.0f, 1);
  EXPECT_THAT(solver->SetParticles(p),
              StatusIs(absl::StatusCode::kInvalidArgument, "particles[1]"));
  p.x.pop_back();
  EXPECT_THAT(solver->SetParticles(p),
              StatusIs(absl::StatusCode::kInvalidArgument, "differ in length"));
  EXPECT_EQ(solver->alive(), 0);
}

TEST_P(SolverSuite, BuffersGrowPastTheirInitialCapacityKeepingEveryParticle) {
  const CellMap cells = Build(MakeRoom(1.0, 1.0, 1.0, 0.1));
  std::unique_ptr<Solver> solver = Make(cells, ModelParams{});
  ASSERT_NE(solver, nullptr);
  EmissionPlan plan;
  plan.seed = 7;
  EmissionPlan::Burst burst;
  burst.x_m = 0.5f;
  burst.z_m = 0.5f;
  burst.half_side_m = 0.3f;
  burst.count = 3000;
  plan.bursts.push_back(burst);
  uint32_t emitted = 0;
  for (uint64_t step = 0; step < 6; ++step) {  // 3000 births a step: several doublings
    plan.step = step;
    plan.bursts[0].first_id = emitted;
    emitted += plan.bursts[0].count;
    ASSERT_TRUE(solver->Step(plan).ok());
  }
  ExpectInvariants(cells, *solver, emitted);
  ParticleSet now;
  ASSERT_TRUE(solver->ReadParticles(&now).ok());
  std::vector<uint32_t> ids = now.id;
  std::sort(ids.begin(), ids.end());
  std::vector<uint32_t> expected(emitted);
  for (uint32_t i = 0; i < emitted; ++i) expected[i] = i;
  EXPECT_EQ(ids, expected);
}

TEST_P(SolverSuite, BirthsFillTheBurstsPlumeColumn) {
  const CellMap cells = Build(MakeRoom(1.0, 2.0, 1.0, 0.1));
  std::unique_ptr<Solver> solver = Make(cells, ModelParams{});
  ASSERT_NE(solver, nullptr);
  EmissionPlan plan;
  plan.seed = 11;
  EmissionPlan::Burst burst;
  burst.x_m = 0.5f;
  burst.z_m = 0.5f;
  burst.half_side_m = 0.2f;
  burst.column_m = 1.45f;  // births over y in [0, 1.5)
  burst.count = 2000;
  plan.bursts.push_back(burst);
  ASSERT_TRUE(solver->Step(plan).ok());
  ExpectInvariants(cells, *solver, 2000);
  ParticleSet now;
  ASSERT_TRUE(solver->ReadParticles(&now).ok());
  ASSERT_EQ(now.size(), 2000u);
  // Placed by PlaceBirth on every backend; a step moves a particle by at most MaxStepCells.
  const auto reach = static_cast<float>(ModelParams{}.MaxStepCells(0.1) * 0.1);
  int upper_half = 0;
  for (size_t i = 0; i < now.size(); ++i) {
    EXPECT_LT(now.y[i], 1.5f + reach);
    upper_half += now.y[i] >= 0.75f;
  }
  EXPECT_GT(upper_half, 800);
  EXPECT_LT(upper_half, 1200);
}

}  // namespace
}  // namespace smoke::sim
