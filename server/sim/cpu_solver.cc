#include "server/sim/cpu_solver.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <vector>

#include "server/sim/model_tables.h"
#include "server/sim/particle_motion.h"
#include "server/sim/sample_pattern.h"
#include "server/sim/thread_pool.h"

namespace smoke::sim {
namespace {

// Steps between two sorts by cell. Particles cross at most a cell or so per step, so most runs
// survive a few steps; sorting every step costs more than the runs it saves.
constexpr int kSortInterval = 4;
constexpr uint32_t kExited = std::numeric_limits<uint32_t>::max();

// An inclusive box of interior cell coordinates; empty when lo > hi on x.
struct CellBox {
  int lo[3] = {std::numeric_limits<int>::max(), 0, 0};
  int hi[3] = {std::numeric_limits<int>::min(), 0, 0};
  bool empty() const { return lo[0] > hi[0]; }
  void Add(const CellCoord& c) {
    if (empty()) {
      lo[0] = hi[0] = c.i;
      lo[1] = hi[1] = c.j;
      lo[2] = hi[2] = c.k;
      return;
    }
    lo[0] = std::min(lo[0], c.i), hi[0] = std::max(hi[0], c.i);
    lo[1] = std::min(lo[1], c.j), hi[1] = std::max(hi[1], c.j);
    lo[2] = std::min(lo[2], c.k), hi[2] = std::max(hi[2], c.k);
  }
  void Add(const CellBox& other) {
    if (other.empty()) return;
    Add(CellCoord{other.lo[0], other.lo[1], other.lo[2]});
    Add(CellCoord{other.hi[0], other.hi[1], other.hi[2]});
  }
};

// What every particle in one cell shares: displacement a0 + heat * a1 (metres) and heat decay.
struct CellField {
  float a0[3];
  float a1[3];
  float decay;
};

class CpuSolver final : public Solver {
 public:
  CpuSolver(const CellMap& cells, const ModelParams& params, int threads)
      : cells_(cells),
        params_(params),
        tables_(ModelTables::Build(params)),
        pool_(threads),
        u_dt_(static_cast<float>(params.speed_scale_m_per_s * params.dt_s)),
        dt_over_tau_(static_cast<float>(params.dt_s / params.heat_decay_s)),
        thin_(static_cast<float>(params.thin_cooling_factor)),
        inv_rho0_(1.0f / tables_.target_density) {
    const auto& pattern = SamplePattern();
    for (int j = 0; j < tables_.sample_count; ++j) {
      const SampleVector& s = pattern[j];
      steps_.push_back((s.dx + cells.stride_y() * s.dy + cells.stride_z() * s.dz) / s.level);
    }
    RebuildGrid();
  }

  absl::string_view name() const override { return "cpu"; }
  int64_t alive() const override { return static_cast<int64_t>(p_.size()); }
  int64_t exited() const override { return exited_; }

  absl::Status Step(const ParticleSet& births) override {
    if (cells_.version() != cells_version_) RebuildGrid();
    for (size_t b = 0; b < births.size(); ++b) {
      p_.push_back(births.x[b], births.y[b], births.z[b], births.heat[b], births.id[b]);
      const CellCoord c = cells_.CellOf(births.x[b], births.y[b], births.z[b]);
      const auto index = static_cast<uint32_t>(cells_.Index(c));
      cell_.push_back(index);
      ++grid_[index];
      dirty_.Add(c);
    }
    if (p_.empty()) return absl::OkStatus();  // nothing to move, nothing to recount

    Update();
    Compact();
    Recount();
    if (++steps_since_sort_ >= kSortInterval) {
      SortByCell();
      steps_since_sort_ = 0;
    }
    return absl::OkStatus();
  }

  absl::Status ReadDensity(std::vector<uint32_t>* counts) const override {
    counts->assign(static_cast<size_t>(cells_.interior_cells()), 0);
    if (dirty_.empty()) return absl::OkStatus();
    for (int k = dirty_.lo[2]; k <= dirty_.hi[2]; ++k) {
      for (int j = dirty_.lo[1]; j <= dirty_.hi[1]; ++j) {
        for (int i = dirty_.lo[0]; i <= dirty_.hi[0]; ++i) {
          const int64_t index = cells_.Index(i, j, k);
          if (cells_.Type(index) != CellType::kFree) continue;
          (*counts)[static_cast<size_t>(i + cells_.nx() * (j + int64_t{cells_.ny()} * k))] =
              grid_[static_cast<size_t>(index)];
        }
      }
    }
    return absl::OkStatus();
  }

  absl::Status ReadParticles(ParticleSet* out) const override {
    *out = p_;
    return absl::OkStatus();
  }

  absl::Status SetParticles(const ParticleSet& particles) override {
    if (absl::Status st = CheckParticles(cells_, particles); !st.ok()) return st;
    p_ = particles;
    exited_ = 0;
    steps_since_sort_ = 0;
    RebuildGrid();
    return absl::OkStatus();
  }

 private:
  CellField Field(uint32_t cell) const {
    const auto& pattern = SamplePattern();
    float a0[3] = {0.0f, 0.0f, 0.0f};
    float a1[3] = {0.0f, 0.0f, 0.0f};
    float den = 0.0f;
    const uint32_t* grid = grid_.data() + cell;
    for (int j = 0; j < tables_.sample_count; ++j) {
      const int64_t step = steps_[static_cast<size_t>(j)];
      const float f = tables_.SampleF(pattern[j].level, [&](int m) { return grid[m * step]; });
      const bool attract = f >= 0.0f;
      const float fb = f * (attract ? tables_.attract_base[j] : tables_.repel_base[j]);
      const float fs = f * (attract ? tables_.attract_slope[j] : tables_.repel_slope[j]);
      const float sx = static_cast<float>(pattern[j].dx);
      const float sy = static_cast<float>(pattern[j].dy);
      const float sz = static_cast<float>(pattern[j].dz);
      a0[0] += sx * fb, a0[1] += sy * fb, a0[2] += sz * fb;
      a1[0] += sx * fs, a1[1] += sy * fs, a1[2] += sz * fs;
      den += std::fabs(f);
    }
    const float scale = den > 0.0f ? u_dt_ / den : 0.0f;
    return {{a0[0] * scale, a0[1] * scale, a0[2] * scale},
            {a1[0] * scale, a1[1] * scale, a1[2] * scale},
            HeatDecay(dt_over_tau_, thin_, static_cast<float>(grid_[cell]), inv_rho0_)};
  }

  void Update() {
    std::vector<int64_t> exited_per_chunk(static_cast<size_t>(pool_.threads()), 0);
    pool_.ParallelFor(static_cast<int64_t>(p_.size()), [&](int chunk, int64_t begin, int64_t end) {
      uint32_t last = kExited;
      CellField field{};
      int64_t exited = 0;
      for (int64_t q = begin; q < end; ++q) {
        const auto i = static_cast<size_t>(q);
        if (cell_[i] != last) {
          last = cell_[i];
          field = Field(last);
        }
        const float h = p_.heat[i];
        p_.heat[i] = h * field.decay;
        if (MoveParticle(cells_, p_.x[i], p_.y[i], p_.z[i], field.a0[0] + h * field.a1[0],
                         field.a0[1] + h * field.a1[1],
                         field.a0[2] + h * field.a1[2]) == MoveResult::kExited) {
          cell_[i] = kExited;
          ++exited;
        }
      }
      exited_per_chunk[static_cast<size_t>(chunk)] = exited;
    });
    for (int64_t e : exited_per_chunk) exited_ += e;
  }

  // Removes exited particles, keeping the order of the rest.
  void Compact() {
    size_t out = 0;
    for (size_t i = 0; i < p_.size(); ++i) {
      if (cell_[i] == kExited) continue;
      if (out != i) {
        p_.x[out] = p_.x[i];
        p_.y[out] = p_.y[i];
        p_.z[out] = p_.z[i];
        p_.heat[out] = p_.heat[i];
        p_.id[out] = p_.id[i];
      }
      ++out;
    }
    if (out == p_.size()) return;
    p_.x.resize(out);
    p_.y.resize(out);
    p_.z.resize(out);
    p_.heat.resize(out);
    p_.id.resize(out);
    cell_.resize(out);
  }

  // Resets the cells of the last dirty box to their empty values.
  void ClearDirty() {
    if (dirty_.empty()) return;
    for (int k = dirty_.lo[2]; k <= dirty_.hi[2]; ++k) {
      for (int j = dirty_.lo[1]; j <= dirty_.hi[1]; ++j) {
        const int64_t row = cells_.Index(dirty_.lo[0], j, k);
        const int64_t len = dirty_.hi[0] - dirty_.lo[0] + 1;
        std::copy_n(base_.begin() + row, len, grid_.begin() + row);
      }
    }
    dirty_ = CellBox{};
  }

  // Recounts the grid from the particles' positions and refreshes their cells and the box.
  void Recount() {
    ClearDirty();
    cell_.resize(p_.size());
    std::vector<CellBox> boxes(static_cast<size_t>(pool_.threads()));
    pool_.ParallelFor(static_cast<int64_t>(p_.size()), [&](int chunk, int64_t begin, int64_t end) {
      CellBox box;
      for (int64_t q = begin; q < end; ++q) {
        const auto i = static_cast<size_t>(q);
        const CellCoord c = cells_.CellOf(p_.x[i], p_.y[i], p_.z[i]);
        const auto index = static_cast<uint32_t>(cells_.Index(c));
        cell_[i] = index;
        std::atomic_ref<uint32_t>(grid_[index]).fetch_add(1, std::memory_order_relaxed);
        box.Add(c);
      }
      boxes[static_cast<size_t>(chunk)] = box;
    });
    for (const CellBox& box : boxes) dirty_.Add(box);
  }

  // Stable counting sort of the particles by cell index, over the dirty box.
  void SortByCell() {
    if (dirty_.empty()) return;
    start_.resize(grid_.size());
    uint32_t running = 0;
    for (int k = dirty_.lo[2]; k <= dirty_.hi[2]; ++k) {
      for (int j = dirty_.lo[1]; j <= dirty_.hi[1]; ++j) {
        for (int i = dirty_.lo[0]; i <= dirty_.hi[0]; ++i) {
          const auto index = static_cast<size_t>(cells_.Index(i, j, k));
          start_[index] = running;
          if (cells_.Type(static_cast<int64_t>(index)) == CellType::kFree) running += grid_[index];
        }
      }
    }
    const size_t n = p_.size();
    sorted_.x.resize(n), sorted_.y.resize(n), sorted_.z.resize(n);
    sorted_.heat.resize(n), sorted_.id.resize(n);
    sorted_cell_.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const uint32_t dst = start_[cell_[i]]++;
      sorted_.x[dst] = p_.x[i];
      sorted_.y[dst] = p_.y[i];
      sorted_.z[dst] = p_.z[i];
      sorted_.heat[dst] = p_.heat[i];
      sorted_.id[dst] = p_.id[i];
      sorted_cell_[dst] = cell_[i];
    }
    std::swap(p_, sorted_);
    std::swap(cell_, sorted_cell_);
  }

  // Recomputes the empty-cell values from the cell map and recounts every particle.
  void RebuildGrid() {
    cells_version_ = cells_.version();
    base_.assign(static_cast<size_t>(cells_.padded_cells()), 0);
    for (int64_t i = 0; i < cells_.padded_cells(); ++i) {
      if (cells_.Type(i) == CellType::kSolid) base_[static_cast<size_t>(i)] = ModelTables::kSolidCount;
    }
    grid_ = base_;
    dirty_ = CellBox{};
    Recount();
  }

  const CellMap& cells_;
  const ModelParams params_;
  const ModelTables tables_;
  ThreadPool pool_;
  const float u_dt_;
  const float dt_over_tau_;
  const float thin_;
  const float inv_rho0_;
  std::vector<int64_t> steps_;  // flat grid offset of each sample's direction (s / level)

  ParticleSet p_;
  std::vector<uint32_t> cell_;  // padded grid index of each particle (kExited once it left)
  std::vector<uint32_t> grid_;  // particle counts; base_ values outside dirty_
  std::vector<uint32_t> base_;  // what each cell reads when it holds no particle
  CellBox dirty_;               // the cells that may differ from base_
  uint64_t cells_version_ = 0;
  int64_t exited_ = 0;
  int steps_since_sort_ = 0;

  // Scratch for SortByCell, kept to avoid reallocating.
  std::vector<uint32_t> start_;
  ParticleSet sorted_;
  std::vector<uint32_t> sorted_cell_;
};

}  // namespace

std::unique_ptr<Solver> CreateCpuSolver(const CellMap& cells, const ModelParams& params,
                                        int threads) {
  return std::make_unique<CpuSolver>(cells, params, threads);
}

}  // namespace smoke::sim
