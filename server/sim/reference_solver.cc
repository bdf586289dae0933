#include "server/sim/reference_solver.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "server/sim/model_tables.h"
#include "server/sim/particle_motion.h"
#include "server/sim/sample_pattern.h"

namespace smoke::sim {
namespace {

struct Particle {
  float x, y, z, heat;
  uint32_t id;
};

class ReferenceSolver final : public Solver {
 public:
  ReferenceSolver(const CellMap& cells, const ModelParams& params)
      : cells_(cells), params_(params), tables_(ModelTables::Build(params)) {
    Recount();
  }

  absl::string_view name() const override { return "reference"; }
  int64_t alive() const override { return static_cast<int64_t>(particles_.size()); }
  int64_t exited() const override { return exited_; }

  absl::Status Step(const EmissionPlan& births) override {
    for (const EmissionPlan::Burst& burst : births.bursts) {
      for (uint32_t k = 0; k < burst.count; ++k) {
        const BirthPosition b = PlaceBirth(burst, births.seed, births.step, k, cells_);
        particles_.push_back({b.x_m, b.y_m, b.z_m, 1.0f, burst.first_id + k});
      }
    }
    Recount();  // the births join the grid, and any change of the cell map shows

    const auto& pattern = SamplePattern();
    const float u_dt = static_cast<float>(params_.speed_scale_m_per_s * params_.dt_s);
    const float dt_over_tau = static_cast<float>(params_.dt_s / params_.heat_decay_s);
    const float thin = static_cast<float>(params_.thin_cooling_factor);
    const auto kick_m = params_.TurbulentKickFloatM();
    const uint32_t kick_prefix = rng::KickPrefix(params_.seed, steps_);
    const float inv_rho0 = 1.0f / tables_.target_density;
    const auto dt = static_cast<float>(params_.dt_s);
    std::vector<Particle> kept;
    kept.reserve(particles_.size());
    for (Particle p : particles_) {
      const CellCoord c = cells_.CellOf(p.x, p.y, p.z);
      const uint32_t own = grid_[cells_.Index(c)];
      float num[3] = {0.0f, 0.0f, 0.0f};
      float den = 0.0f;
      for (int j = 0; j < tables_.sample_count; ++j) {
        const SampleVector& s = pattern[j];
        const float f = tables_.SampleF(s.level, [&](int m) {
          return grid_[cells_.Index(c.i + m * s.dx / s.level, c.j + m * s.dy / s.level,
                                    c.k + m * s.dz / s.level)];
        });
        // The heat the bias sees: the particle's, or its excess over the gas it would displace,
        // the cooler of the sample cell and that cell's layer (ModelTables).
        float excess = p.heat;
        if (tables_.relative_heat) {
          const auto at = static_cast<size_t>(cells_.Index(c.i + s.dx, c.j + s.dy, c.k + s.dz));
          excess -= std::min(tables_.Warmth(heat_units_[at], grid_[at]),
                             layer_warmth_[static_cast<size_t>(c.j + s.dy + CellMap::kHalo)]);
        }
        const float bias = f >= 0.0f ? tables_.attract_base[j] + excess * tables_.attract_slope[j]
                                     : tables_.repel_base[j] + excess * tables_.repel_slope[j];
        const float w = f * bias;
        num[0] += static_cast<float>(s.dx) * w;
        num[1] += static_cast<float>(s.dy) * w;
        num[2] += static_cast<float>(s.dz) * w;
        den += std::fabs(f);
      }
      const float inv_den = den > 0.0f ? 1.0f / den : 0.0f;
      const float heat = p.heat;  // the bias and the jet use the heat before this step's decay
      p.heat *= HeatDecay(dt_over_tau, thin, static_cast<float>(own), inv_rho0);
      float d[3] = {num[0] * inv_den * u_dt, num[1] * inv_den * u_dt, num[2] * inv_den * u_dt};
      if (cells_.has_outflow()) {
        const float* v = cells_.OutflowVelocity(cells_.Index(c));
        d[0] += v[0] * dt;  // the vent flow (CellMap::SetVentFlux)
        d[1] += v[1] * dt;
        d[2] += v[2] * dt;
      }
      if (cells_.has_ceiling_jet()) {
        const float* v = cells_.CeilingJetVelocity(cells_.Index(c));
        const float flux = CeilingJetFlux(static_cast<float>(own), inv_rho0);
        d[0] += v[0] * dt * flux * heat;
        d[2] += v[1] * dt * flux * heat;
      }
      if (kick_m > 0.0f) AddTurbulentKick(kick_prefix, p.id, kick_m, d);
      if (MoveParticle(cells_, p.x, p.y, p.z, d[0], d[1], d[2]) == MoveResult::kExited) {
        ++exited_;
        continue;
      }
      kept.push_back(p);
    }
    if (!particles_.empty()) ++steps_;
    particles_.swap(kept);
    Recount();
    return absl::OkStatus();
  }

  absl::Status ReadDensity(std::vector<uint32_t>* counts) const override {
    counts->clear();
    counts->reserve(static_cast<size_t>(cells_.interior_cells()));
    for (int k = 0; k < cells_.nz(); ++k) {
      for (int j = 0; j < cells_.ny(); ++j) {
        for (int i = 0; i < cells_.nx(); ++i) {
          const int64_t index = cells_.Index(i, j, k);
          counts->push_back(cells_.Type(index) == CellType::kFree ? grid_[index] : 0);
        }
      }
    }
    return absl::OkStatus();
  }

  absl::Status ReadParticles(ParticleSet* out) const override {
    out->clear();
    out->reserve(particles_.size());
    for (const Particle& p : particles_) out->push_back(p.x, p.y, p.z, p.heat, p.id);
    return absl::OkStatus();
  }

  absl::Status SetParticles(const ParticleSet& particles) override {
    if (absl::Status st = CheckParticles(cells_, particles); !st.ok()) return st;
    particles_.clear();
    for (size_t i = 0; i < particles.size(); ++i) {
      particles_.push_back({particles.x[i], particles.y[i], particles.z[i], particles.heat[i],
                            particles.id[i]});
    }
    exited_ = 0;
    steps_ = 0;
    Recount();
    return absl::OkStatus();
  }

  SolverCounters counters() const override { return {exited_, steps_}; }

  absl::Status RestoreParticles(const ParticleSet& particles, const SolverCounters& counters) override {
    if (absl::Status st = SetParticles(particles); !st.ok()) return st;
    exited_ = counters.exited;
    steps_ = counters.moves;
    return absl::OkStatus();
  }

 private:
  // Clears the whole grid to what the cells read when empty, then counts every particle.
  void Recount() {
    grid_.assign(static_cast<size_t>(cells_.padded_cells()), 0);
    for (int64_t i = 0; i < cells_.padded_cells(); ++i) {
      if (cells_.Type(i) == CellType::kSolid) grid_[static_cast<size_t>(i)] = ModelTables::kSolidCount;
    }
    if (!tables_.relative_heat) {
      for (const Particle& p : particles_) ++grid_[static_cast<size_t>(cells_.IndexOf(p.x, p.y, p.z))];
      return;
    }
    heat_units_.assign(grid_.size(), 0);
    const auto layers = static_cast<size_t>(cells_.padded_y());
    std::vector<uint32_t> layer_units(layers, 0), layer_count(layers, 0);
    for (const Particle& p : particles_) {
      const int64_t index = cells_.IndexOf(p.x, p.y, p.z);
      ++grid_[static_cast<size_t>(index)];
      heat_units_[static_cast<size_t>(index)] += ModelTables::HeatUnits(p.heat);
      const auto layer = static_cast<size_t>(cells_.LayerOf(index));
      layer_units[layer] += ModelTables::RowHeatUnits(p.heat);
      ++layer_count[layer];
    }
    const std::vector<uint32_t> free = cells_.FreeCellsPerLayer();
    layer_warmth_.resize(layers);
    for (size_t y = 0; y < layers; ++y) {
      layer_warmth_[y] = tables_.RowWarmth(layer_units[y], layer_count[y], free[y]);
    }
  }

  const CellMap& cells_;
  const ModelParams params_;
  const ModelTables tables_;
  std::vector<Particle> particles_;
  std::vector<uint32_t> grid_;
  std::vector<uint32_t> heat_units_;  // the heat of each cell's particles (relative_heat only)
  std::vector<float> layer_warmth_;   // RowWarmth of each cell layer by padded y (the same)
  int64_t exited_ = 0;
  uint64_t steps_ = 0;  // Step calls so far: the turbulent kicks' counter
};

}  // namespace

std::unique_ptr<Solver> CreateReferenceSolver(const CellMap& cells, const ModelParams& params) {
  return std::make_unique<ReferenceSolver>(cells, params);
}

}  // namespace smoke::sim
