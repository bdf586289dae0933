#include "server/sim/cpu_solver.h"

#include <algorithm>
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

// Per-cell flags. kNeighboursFree: the cell and its 26 neighbours are free, so a move of at most
// a cell per axis needs no collision test. kSamplesFree: no sample of the pattern lands in a
// solid cell, so the wall rule is not needed.
constexpr uint8_t kNeighboursFree = 1;
constexpr uint8_t kSamplesFree = 2;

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

// What every particle in one cell shares: displacement a0 + heat * a1 (metres), heat decay,
// and whether the cell and its 26 neighbours are all free, so that a move of at most one cell
// per axis needs no collision test.
struct CellField {
  float a0[3];
  float a1[3];
  float decay;
  bool clear;
  float jet[2];  // the ceiling jet's move along x and z per unit heat (particle_motion.h)
};

// A small direct-mapped cache of cell fields, one per worker chunk: particles are only roughly
// in cell order between sorts, and their neighbours in memory mostly share a few cells.
constexpr size_t kFieldCacheSize = 4096;  // entries; 128 KiB, stays in L2
struct FieldCacheEntry {
  uint64_t step = ~uint64_t{0};
  uint32_t cell = kExited;
  CellField field{};
};

class CpuSolver final : public Solver {
 public:
  CpuSolver(const CellMap& cells, const ModelParams& params, int threads)
      : cells_(cells),
        params_(params),
        tables_(ModelTables::Build(params)),
        pool_(threads),
        u_dt_(static_cast<float>(params.speed_scale_m_per_s * params.dt_s)),
        dt_(static_cast<float>(params.dt_s)),
        kick_m_(params.TurbulentKickFloatM()),
        params_seed_(params.seed),
        dt_over_tau_(static_cast<float>(params.dt_s / params.heat_decay_s)),
        thin_(static_cast<float>(params.thin_cooling_factor)),
        inv_rho0_(1.0f / tables_.target_density) {
    const auto& pattern = SamplePattern();
    for (int j = 0; j < tables_.sample_count; ++j) {
      const SampleVector& s = pattern[j];
      const int64_t offset = s.dx + cells.stride_y() * s.dy + cells.stride_z() * s.dz;
      offsets_.push_back(offset);
      steps_.push_back(offset / s.level);
      sx_[j] = static_cast<float>(s.dx);
      sy_[j] = static_cast<float>(s.dy);
      sz_[j] = static_cast<float>(s.dz);
      attract_base_[j] = tables_.attract_base[static_cast<size_t>(j)];
      attract_slope_[j] = tables_.attract_slope[static_cast<size_t>(j)];
      repel_base_[j] = tables_.repel_base[static_cast<size_t>(j)];
      repel_slope_[j] = tables_.repel_slope[static_cast<size_t>(j)];
    }
    RebuildGrid();
  }

  absl::string_view name() const override { return "cpu"; }
  int64_t alive() const override { return static_cast<int64_t>(p_.size()); }
  int64_t exited() const override { return exited_; }

  absl::Status Step(const EmissionPlan& births) override {
    if (cells_.version() != cells_version_) RebuildGrid();
    for (const EmissionPlan::Burst& burst : births.bursts) {
      for (uint32_t k = 0; k < burst.count; ++k) {
        const BirthPosition b = PlaceBirth(burst, births.seed, births.step, k, cells_);
        p_.push_back(b.x_m, b.y_m, b.z_m, 1.0f, burst.first_id + k);
        const CellCoord c = cells_.CellOf(b.x_m, b.y_m, b.z_m);
        const auto index = static_cast<uint32_t>(cells_.Index(c));
        cell_.push_back(index);
        ++grid_[index];
        if (tables_.relative_heat) heat_units_[index] += ModelTables::HeatUnits(1.0f);
        dirty_.Add(c);
      }
    }
    if (p_.empty()) return absl::OkStatus();  // nothing to move, nothing to recount

    if (tables_.relative_heat) UpdateWarmth();
    Update();
    ++moves_;
    Compact();
    CountMoved();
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
    moves_ = 0;
    steps_since_sort_ = 0;
    RebuildGrid();
    return absl::OkStatus();
  }

  SolverCounters counters() const override { return {exited_, moves_}; }

  absl::Status RestoreParticles(const ParticleSet& particles, const SolverCounters& counters) override {
    if (absl::Status st = SetParticles(particles); !st.ok()) return st;
    exited_ = counters.exited;
    moves_ = counters.moves;
    return absl::OkStatus();
  }

 private:
  CellField Field(uint32_t cell) const {
    const uint32_t* grid = grid_.data() + cell;
    const int n = tables_.sample_count;
    // Gather f of every sample first: straight from the table where no sample can reach a
    // solid cell (most of the room), through the wall rule near walls and obstacles. The slots
    // past the samples in use stay 0 and add nothing below.
    alignas(16) float f[kSlots] = {};
    if (flags_[cell] & kSamplesFree) {
      for (int j = 0; j < n; ++j) f[j] = tables_.F(grid[offsets_[static_cast<size_t>(j)]]);
    } else {
      const auto& pattern = SamplePattern();
      for (int j = 0; j < n; ++j) {
        const int64_t step = steps_[static_cast<size_t>(j)];
        f[j] = tables_.SampleF(pattern[j].level, [&](int m) { return grid[m * step]; });
      }
    }
    // With relative heat, the warmth of the gas each sample reads (UpdateWarmth).
    alignas(16) float w[kSlots] = {};
    if (tables_.relative_heat) {
      for (int j = 0; j < n; ++j) w[j] = warmth_[static_cast<size_t>(cell + offsets_[static_cast<size_t>(j)])];
    }
    // The sums in kLanes interleaved lanes (sample j in lane j % kLanes), so that the compiler
    // can keep each sum's lanes in one vector register; the lanes are added at the end.
    float a0[3][kLanes] = {};
    float a1[3][kLanes] = {};
    float dens[kLanes] = {};
    const int slots = (n + kLanes - 1) / kLanes * kLanes;
    for (int q = 0; q < slots; q += kLanes) {
      for (int l = 0; l < kLanes; ++l) {
        const int j = q + l;
        // f * (f >= 0 ? attract : repel), without a branch on the data (the sign of f changes
        // from sample to sample, so a branch mispredicts about as often as not): one of the
        // two parts is exactly zero. (h - E_j) slope_j: the warmth of the gas the sample reads
        // comes off the heat-free part (0 without relative heat).
        const float pos = std::max(f[j], 0.0f);
        const float neg = std::min(f[j], 0.0f);
        const float fs = pos * attract_slope_[j] + neg * repel_slope_[j];
        const float fb = pos * attract_base_[j] + neg * repel_base_[j] - w[j] * fs;
        a0[0][l] += sx_[j] * fb;
        a0[1][l] += sy_[j] * fb;
        a0[2][l] += sz_[j] * fb;
        a1[0][l] += sx_[j] * fs;
        a1[1][l] += sy_[j] * fs;
        a1[2][l] += sz_[j] * fs;
        dens[l] += std::fabs(f[j]);
      }
    }
    auto total = [](const float (&lanes)[kLanes]) {
      return (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
    };
    const float den = total(dens);
    const float scale = den > 0.0f ? u_dt_ / den : 0.0f;
    CellField field{{total(a0[0]) * scale, total(a0[1]) * scale, total(a0[2]) * scale},
                    {total(a1[0]) * scale, total(a1[1]) * scale, total(a1[2]) * scale},
                    HeatDecay(dt_over_tau_, thin_, static_cast<float>(grid[0]), inv_rho0_),
                    (flags_[cell] & kNeighboursFree) != 0,
                    {0.0f, 0.0f}};
    if (cells_.has_ceiling_jet()) {
      const float* v = cells_.CeilingJetVelocity(cell);
      const float flux = CeilingJetFlux(static_cast<float>(grid[0]), inv_rho0_);
      field.jet[0] = v[0] * dt_ * flux;
      field.jet[1] = v[1] * dt_ * flux;
    }
    return field;
  }

  // The warmth of the gas in every cell of the dirty box, the cooler of the cell's own and its
  // layer's mean (ModelTables::Warmth, RowWarmth; 0 outside the box, where no particle is): what
  // a sample that reads the cell subtracts from the particle's heat.
  void UpdateWarmth() {
    std::fill(layer_units_.begin(), layer_units_.end(), 0u);
    std::fill(layer_count_.begin(), layer_count_.end(), 0u);
    for (size_t i = 0; i < p_.size(); ++i) {
      // The layer of the particle's cell (CellOf's y).
      const auto layer = static_cast<size_t>(cells_.AxisCell(p_.y[i], cells_.ny()) + CellMap::kHalo);
      layer_units_[layer] += ModelTables::RowHeatUnits(p_.heat[i]);
      ++layer_count_[layer];
    }
    for (int k = dirty_.lo[2]; k <= dirty_.hi[2]; ++k) {
      for (int j = dirty_.lo[1]; j <= dirty_.hi[1]; ++j) {
        const auto y = static_cast<size_t>(j + CellMap::kHalo);
        const float layer = tables_.RowWarmth(layer_units_[y], layer_count_[y], layer_free_[y]);
        const auto row = static_cast<size_t>(cells_.Index(dirty_.lo[0], j, k));
        for (size_t at = row; at <= row + static_cast<size_t>(dirty_.hi[0] - dirty_.lo[0]); ++at) {
          warmth_[at] = std::min(tables_.Warmth(heat_units_[at], grid_[at]), layer);
        }
      }
    }
  }

  // Moves every particle and records its new cell (kExited once it left) and the box of them.
  void Update() {
    const size_t chunks = static_cast<size_t>(pool_.threads());
    std::vector<int64_t> exited_per_chunk(chunks, 0);
    std::vector<CellBox> boxes(chunks);
    const float h_cell = cells_.cell_size_m();
    ++update_count_;
    caches_.resize(chunks);
    const uint32_t kick_prefix = rng::KickPrefix(params_seed_, moves_);
    pool_.ParallelFor(static_cast<int64_t>(p_.size()), [&](int chunk, int64_t begin, int64_t end) {
      std::vector<FieldCacheEntry>& cache = caches_[static_cast<size_t>(chunk)];
      cache.resize(kFieldCacheSize);
      int64_t exited = 0;
      CellBox box;
      for (int64_t q = begin; q < end; ++q) {
        const auto i = static_cast<size_t>(q);
        FieldCacheEntry& entry = cache[cell_[i] % kFieldCacheSize];
        if (entry.cell != cell_[i] || entry.step != update_count_) {
          entry.cell = cell_[i];
          entry.step = update_count_;
          entry.field = Field(cell_[i]);
        }
        const CellField& field = entry.field;
        const float h = p_.heat[i];
        p_.heat[i] = h * field.decay;
        float d[3] = {field.a0[0] + h * field.a1[0], field.a0[1] + h * field.a1[1],
                      field.a0[2] + h * field.a1[2]};
        if (cells_.has_outflow()) {
          const float* v = cells_.OutflowVelocity(cell_[i]);
          d[0] += v[0] * dt_;  // the vent flow (CellMap::SetVentFlux)
          d[1] += v[1] * dt_;
          d[2] += v[2] * dt_;
        }
        if (cells_.has_ceiling_jet()) {
          d[0] += field.jet[0] * h;
          d[2] += field.jet[1] * h;
        }
        if (kick_m_ > 0.0f) AddTurbulentKick(kick_prefix, p_.id[i], kick_m_, d);
        const float dx = d[0], dy = d[1], dz = d[2];
        if (field.clear && std::fabs(dx) <= h_cell && std::fabs(dy) <= h_cell &&
            std::fabs(dz) <= h_cell) {
          // What MoveParticle does in one sub-step through free cells, without the tests.
          p_.x[i] += dx;
          p_.y[i] += dy;
          p_.z[i] += dz;
        } else if (MoveParticle(cells_, p_.x[i], p_.y[i], p_.z[i], dx, dy, dz) ==
                   MoveResult::kExited) {
          cell_[i] = kExited;
          ++exited;
          continue;
        }
        const CellCoord c = cells_.CellOf(p_.x[i], p_.y[i], p_.z[i]);
        cell_[i] = static_cast<uint32_t>(cells_.Index(c));
        box.Add(c);
      }
      exited_per_chunk[static_cast<size_t>(chunk)] = exited;
      boxes[static_cast<size_t>(chunk)] = box;
    });
    for (int64_t e : exited_per_chunk) exited_ += e;
    moved_box_ = CellBox{};
    for (const CellBox& box : boxes) moved_box_.Add(box);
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
        cell_[out] = cell_[i];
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
        if (tables_.relative_heat) {
          std::fill_n(heat_units_.begin() + row, len, 0u);
          std::fill_n(warmth_.begin() + row, len, 0.0f);
        }
      }
    }
    dirty_ = CellBox{};
  }

  // Recounts the grid from the cells Update recorded.
  void CountMoved() {
    ClearDirty();
    for (uint32_t index : cell_) ++grid_[index];
    if (tables_.relative_heat) {
      for (size_t i = 0; i < cell_.size(); ++i) {
        heat_units_[cell_[i]] += ModelTables::HeatUnits(p_.heat[i]);
      }
    }
    dirty_ = moved_box_;
  }

  // Recounts the grid from the particles' positions, refreshing their cells and the box.
  void CountAll() {
    ClearDirty();
    cell_.resize(p_.size());
    for (size_t i = 0; i < p_.size(); ++i) {
      const CellCoord c = cells_.CellOf(p_.x[i], p_.y[i], p_.z[i]);
      cell_[i] = static_cast<uint32_t>(cells_.Index(c));
      ++grid_[cell_[i]];
      if (tables_.relative_heat) heat_units_[cell_[i]] += ModelTables::HeatUnits(p_.heat[i]);
      dirty_.Add(c);
    }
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

  // Sets every cell of a padded-grid mask that lies within Chebyshev distance `radius` of a set
  // cell (a separable max filter, one pass per axis).
  void Dilate(std::vector<uint8_t>* mask, int radius) const {
    const int64_t strides[3] = {1, cells_.stride_y(), cells_.stride_z()};
    const int extents[3] = {cells_.padded_x(), cells_.padded_y(), cells_.padded_z()};
    std::vector<int> prefix;
    for (int axis = 0; axis < 3; ++axis) {
      const int n = extents[axis];
      const int64_t stride = strides[axis];
      prefix.resize(static_cast<size_t>(n) + 1);
      // One line along `axis` through every cell of the plane of the other two axes.
      const int a = axis == 0 ? 1 : 0;
      const int b = axis == 2 ? 1 : 2;
      for (int64_t u = 0; u < extents[a]; ++u) {
        for (int64_t v = 0; v < extents[b]; ++v) {
          uint8_t* line = mask->data() + u * strides[a] + v * strides[b];
          prefix[0] = 0;
          for (int c = 0; c < n; ++c) prefix[c + 1] = prefix[c] + line[c * stride];
          for (int c = 0; c < n; ++c) {
            const int lo = std::max(0, c - radius);
            const int hi = std::min(n - 1, c + radius);
            line[c * stride] = prefix[hi + 1] > prefix[lo] ? 1 : 0;
          }
        }
      }
    }
  }

  // Recomputes the empty-cell values from the cell map and recounts every particle.
  void RebuildGrid() {
    cells_version_ = cells_.version();
    base_.assign(static_cast<size_t>(cells_.padded_cells()), 0);
    for (int64_t i = 0; i < cells_.padded_cells(); ++i) {
      if (cells_.Type(i) == CellType::kSolid) base_[static_cast<size_t>(i)] = ModelTables::kSolidCount;
    }
    grid_ = base_;
    if (tables_.relative_heat) {
      heat_units_.assign(base_.size(), 0u);
      layer_free_ = cells_.FreeCellsPerLayer();
      layer_units_.assign(layer_free_.size(), 0u);
      layer_count_.assign(layer_free_.size(), 0u);
      warmth_.assign(base_.size(), 0.0f);
    }
    dirty_ = CellBox{};
    // A cell is kNeighboursFree when no non-free cell lies within Chebyshev distance 1, and
    // kSamplesFree when no solid cell lies within distance 3 (the reach of the pattern; the
    // box is a little stricter than the 46 samples, which only costs the odd slow path).
    std::vector<uint8_t> not_free(base_.size()), solid(base_.size());
    for (int64_t i = 0; i < cells_.padded_cells(); ++i) {
      not_free[static_cast<size_t>(i)] = cells_.Type(i) != CellType::kFree;
      solid[static_cast<size_t>(i)] = cells_.Type(i) == CellType::kSolid;
    }
    Dilate(&not_free, 1);
    Dilate(&solid, CellMap::kHalo);
    flags_.assign(base_.size(), 0);
    for (size_t i = 0; i < flags_.size(); ++i) {
      flags_[i] = static_cast<uint8_t>((not_free[i] ? 0 : kNeighboursFree) |
                                       (solid[i] ? 0 : kSamplesFree));
    }
    CountAll();
    SortByCell();
    steps_since_sort_ = 0;
  }

  const CellMap& cells_;
  const ModelParams params_;
  const ModelTables tables_;
  ThreadPool pool_;
  const float u_dt_;
  const float dt_;      // the step, s (outflow velocities to moves)
  const float kick_m_;  // turbulent kick amplitude (particle_motion.h)
  const uint64_t params_seed_;
  uint64_t moves_ = 0;  // Step calls that moved particles: the turbulent kicks' counter
  const float dt_over_tau_;
  const float thin_;
  const float inv_rho0_;
  std::vector<int64_t> offsets_;  // flat grid offset of each sample in use
  std::vector<int64_t> steps_;    // flat grid offset of each sample's direction (s / level)
  // Per sample slot, zero past the samples in use: the sample vectors as floats and the bias
  // tables (ModelTables), aligned for Field's lanes.
  static constexpr int kLanes = 4;
  static constexpr int kSlots = (kSampleCount + kLanes - 1) / kLanes * kLanes;
  alignas(16) float sx_[kSlots] = {};
  alignas(16) float sy_[kSlots] = {};
  alignas(16) float sz_[kSlots] = {};
  alignas(16) float attract_base_[kSlots] = {};
  alignas(16) float attract_slope_[kSlots] = {};
  alignas(16) float repel_base_[kSlots] = {};
  alignas(16) float repel_slope_[kSlots] = {};

  ParticleSet p_;
  std::vector<uint32_t> cell_;  // padded grid index of each particle (kExited once it left)
  std::vector<uint32_t> grid_;  // particle counts; base_ values outside dirty_
  // Relative heat only: each cell layer's free cells, particles' heat and count, by padded y,
  // and each cell's warmth (UpdateWarmth).
  std::vector<uint32_t> layer_free_, layer_units_, layer_count_;
  std::vector<float> warmth_;
  std::vector<uint32_t> heat_units_;  // each cell's heat (relative_heat only); 0 outside dirty_
  std::vector<uint32_t> base_;  // what each cell reads when it holds no particle
  std::vector<uint8_t> flags_;  // per cell: kNeighboursFree | kSamplesFree
  CellBox dirty_;               // the cells that may differ from base_
  CellBox moved_box_;           // the cells the last Update moved particles into
  uint64_t cells_version_ = 0;
  int64_t exited_ = 0;
  int steps_since_sort_ = 0;

  uint64_t update_count_ = 0;                       // stamps the field caches
  std::vector<std::vector<FieldCacheEntry>> caches_;  // one per chunk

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
