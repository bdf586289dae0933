#include "server/gpu/gpu_solver.h"

#include <GLES3/gl31.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstddef>
#include <utility>

#include "absl/strings/str_cat.h"
#include "gl/gl_status.h"
#include "server/gpu/compute_program.h"
#include "server/gpu/gl_buffer.h"
#include "server/sim/model_tables.h"
#include "server/sim/sample_pattern.h"
#include "shaders/sim/sim_bindings.h"

namespace smoke::gpu {
namespace {

using bindings::Counters;
using bindings::SampleTable;
using bindings::StepParams;
using sim::CellMap;
using sim::CellType;
using sim::EmissionPlan;
using sim::ModelParams;
using sim::ModelTables;
using sim::ParticleSet;

// The layouts the shaders assume (std140/std430 of 4-byte scalars is the C layout).
static_assert(sizeof(StepParams) == 40 * 4 && sizeof(StepParams) % 16 == 0);
static_assert(offsetof(StepParams, inv_cell_size) == 8 * 4);
static_assert(offsetof(StepParams, region_lo_x) == 16 * 4);
static_assert(offsetof(StepParams, rng_seed_lo) == 26 * 4);
static_assert(offsetof(StepParams, emit_half_side_m) == 34 * 4);
static_assert(offsetof(StepParams, emit_column_m) == 36 * 4);
static_assert(sizeof(SampleTable) == 9 * SMOKE_SAMPLE_SLOTS * 4);
static_assert(offsetof(SampleTable, repel_slope) == 8 * SMOKE_SAMPLE_SLOTS * 4);
static_assert(sizeof(Counters) == 16);
static_assert(SMOKE_SAMPLE_SLOTS >= sim::kSampleCount);
static_assert(SMOKE_HALO == CellMap::kHalo);
static_assert(SMOKE_SOLID_COUNT == ModelTables::kSolidCount);
static_assert(SMOKE_CELL_FREE == static_cast<unsigned>(CellType::kFree) &&
              SMOKE_CELL_SOLID == static_cast<unsigned>(CellType::kSolid) &&
              SMOKE_CELL_OPEN == static_cast<unsigned>(CellType::kOpen));

constexpr size_t kParticleBytes = 4 * sizeof(float);  // vec4 (x, y, z, heat)

class Clock {
 public:
  explicit Clock(bool on) : on_(on) {
    if (on_) glFinish();
    start_ = std::chrono::steady_clock::now();
  }
  // Seconds since the start or the last Lap, after the GPU finished (0 when off).
  double Lap() {
    if (!on_) return 0.0;
    glFinish();
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - start_).count();
    start_ = now;
    return s;
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point start_;
};

class GlesSolver final : public GpuSolver {
 public:
  GlesSolver(const CellMap& cells, const ModelParams& params,
             std::unique_ptr<gl::EglContext> context)
      : cells_(cells), params_(params), tables_(ModelTables::Build(params)),
        context_(std::move(context)) {}

  // The GL members are destroyed after this body and before context_ (declared first), so they
  // go with their context current.
  ~GlesSolver() override { (void)context_->MakeCurrent(); }

  absl::Status Init(int64_t initial_capacity) {
    SMOKE_GL_RETURN_IF_ERROR(context_->MakeCurrent());
    const ShaderDefines none;
    // The grid programs sum the cells' heat as well with relative buoyancy (ModelTables).
    const ShaderDefines grid_defines = {{"SMOKE_RELATIVE_HEAT", tables_.relative_heat ? "1" : "0"}};
    SMOKE_GL_RETURN_IF_ERROR(Load("sim/grid_clear.comp", grid_defines, &clear_));
    SMOKE_GL_RETURN_IF_ERROR(Load("sim/grid_splat.comp", grid_defines, &splat_));
    SMOKE_GL_RETURN_IF_ERROR(Load("sim/compact_scan.comp", none, &scan_));
    SMOKE_GL_RETURN_IF_ERROR(Load("sim/compact_block_sums.comp", none, &block_sums_program_));
    SMOKE_GL_RETURN_IF_ERROR(Load("sim/compact_scatter.comp", none, &scatter_));
    SMOKE_GL_RETURN_IF_ERROR(Load("sim/density_gather.comp", none, &gather_));
    SMOKE_GL_RETURN_IF_ERROR(Load("sim/emit.comp", none, &emit_));

    // The parameters that stay fixed for the solver's life.
    params_block_ = StepParams{};
    params_block_.stride_y = static_cast<int>(cells_.stride_y());
    params_block_.stride_z = static_cast<int>(cells_.stride_z());
    params_block_.nx = cells_.nx();
    params_block_.ny = cells_.ny();
    params_block_.nz = cells_.nz();
    params_block_.attraction_size = static_cast<int>(tables_.attraction.size());
    params_block_.inv_cell_size = 1.0f / cells_.cell_size_m();
    params_block_.cell_size_m = cells_.cell_size_m();
    params_block_.u_dt_m = static_cast<float>(params_.speed_scale_m_per_s * params_.dt_s);
    params_block_.dt_over_tau = static_cast<float>(params_.dt_s / params_.heat_decay_s);
    params_block_.kick_m = params_.TurbulentKickFloatM();
    params_block_.thin_factor = static_cast<float>(params_.thin_cooling_factor);
    params_block_.inv_rho0 = 1.0f / tables_.target_density;
    params_block_.rho0 = tables_.target_density;
    params_block_.padded_cells = static_cast<int>(cells_.padded_cells());
    params_block_.padded_y = cells_.padded_y();

    SampleTable table{};
    const auto& pattern = sim::SamplePattern();
    for (int j = 0; j < sim::kSampleCount; ++j) {
      const sim::SampleVector& s = pattern[static_cast<size_t>(j)];
      if (s.dx % s.level != 0 || s.dy % s.level != 0 || s.dz % s.level != 0) {
        return absl::InternalError(absl::StrCat("sample ", j, " is not a multiple of its level"));
      }
      table.step_offset[j] = static_cast<int>(s.dx / s.level + cells_.stride_y() * (s.dy / s.level) +
                                              cells_.stride_z() * (s.dz / s.level));
      table.level[j] = s.level;
      table.dx[j] = static_cast<float>(s.dx);
      table.dy[j] = static_cast<float>(s.dy);
      table.dz[j] = static_cast<float>(s.dz);
      table.attract_base[j] = tables_.attract_base[static_cast<size_t>(j)];
      table.attract_slope[j] = tables_.attract_slope[static_cast<size_t>(j)];
      table.repel_base[j] = tables_.repel_base[static_cast<size_t>(j)];
      table.repel_slope[j] = tables_.repel_slope[static_cast<size_t>(j)];
    }
    const size_t padded = static_cast<size_t>(cells_.padded_cells());
    SMOKE_GL_RETURN_IF_ERROR(Assign(GlBuffer::Create(sizeof(table), &table), &samples_));
    SMOKE_GL_RETURN_IF_ERROR(Assign(
        GlBuffer::Create(tables_.attraction.size() * sizeof(float), tables_.attraction.data()),
        &attraction_));
    // Counts; with relative heat the cells' heat units, then the layers' heat, count and free
    // cells (sim_bindings.h).
    const size_t layers = static_cast<size_t>(cells_.padded_y());
    const size_t grid_words = tables_.relative_heat ? 2 * padded + 3 * layers : padded;
    SMOKE_GL_RETURN_IF_ERROR(Assign(GlBuffer::Create(grid_words * sizeof(uint32_t)), &grid_));
    // The cell types, then (rooms with side-wall openings) each cell's vent-flow move per step
    // along x, y and z as float bits (CellMap::OutflowVelocity times dt), then (rooms with a
    // physical fire) its ceiling-jet move the same way (CellMap::CeilingJetVelocity times dt).
    SMOKE_GL_RETURN_IF_ERROR(
        Assign(GlBuffer::Create(TypeWords() * padded * sizeof(uint32_t)), &cell_types_));
    SMOKE_GL_RETURN_IF_ERROR(Assign(GlBuffer::Create(sizeof(StepParams)), &uniforms_));
    const Counters zero{};
    SMOKE_GL_RETURN_IF_ERROR(Assign(GlBuffer::Create(sizeof(Counters), &zero), &counters_));
    SMOKE_GL_RETURN_IF_ERROR(Reserve(std::max<int64_t>(initial_capacity, 1)));
    SMOKE_GL_RETURN_IF_ERROR(UploadCellTypes());
    return RebuildGrid();
  }

  absl::string_view name() const override { return "gpu"; }
  const std::string& renderer() const override { return context_->renderer(); }
  int64_t alive() const override { return count_; }
  int64_t exited() const override { return exited_; }

  absl::Status Step(const EmissionPlan& births) override {
    SMOKE_GL_RETURN_IF_ERROR(context_->MakeCurrent());
    Clock clock(timings_on_);
    if (cells_.version() != cells_version_) {
      SMOKE_GL_RETURN_IF_ERROR(UploadCellTypes());
      SMOKE_GL_RETURN_IF_ERROR(RebuildGrid());
    } else if (cells_.flow_version() != flow_version_) {
      SMOKE_GL_RETURN_IF_ERROR(UploadCellTypes());  // the flow moved; no cell changed type
    }
    const int64_t n_births = births.total();
    if (n_births > 0) {
      SMOKE_GL_RETURN_IF_ERROR(Reserve(count_ + n_births));
      SMOKE_GL_RETURN_IF_ERROR(Emit(births, count_));
      SMOKE_GL_RETURN_IF_ERROR(Splat(count_, count_ + n_births));
    }
    const int64_t count = count_ + n_births;
    if (count == 0) return absl::OkStatus();
    const double splat_births_s = clock.Lap();

    BindAll();
    params_block_.rng_seed_lo = static_cast<uint32_t>(params_.seed);
    params_block_.rng_seed_hi = static_cast<uint32_t>(params_.seed >> 32);
    params_block_.rng_a = static_cast<uint32_t>(steps_);
    SMOKE_GL_RETURN_IF_ERROR(
        Run(update_programs_[has_openings_ ? 1 : 0][has_obstacles_ ? 1 : 0], 0, count, count));
    ++steps_;
    const double update_s = clock.Lap();

    int64_t alive = count;
    int64_t exited = exited_;
    if (has_openings_) {
      params_block_.block_count = static_cast<int>(
          (count + SMOKE_WORKGROUP_SIZE - 1) / SMOKE_WORKGROUP_SIZE);
      SMOKE_GL_RETURN_IF_ERROR(Run(scan_, 0, count, count));
      SMOKE_GL_RETURN_IF_ERROR(Run(block_sums_program_, 0, count, SMOKE_WORKGROUP_SIZE));
      SMOKE_GL_RETURN_IF_ERROR(Run(scatter_, 0, count, count));
      Counters counters{};
      SMOKE_GL_RETURN_IF_ERROR(counters_.Read(0, sizeof(counters), &counters));
      alive = counters.alive;
      exited = counters.exited;
      std::swap(particles_, particles_out_);
      std::swap(ids_, ids_out_);
    }
    const double compact_s = clock.Lap();

    count_ = alive;
    exited_ = exited;
    SMOKE_GL_RETURN_IF_ERROR(RebuildGrid());
    timings_.splat_s += splat_births_s + clock.Lap();
    timings_.update_s += update_s;
    timings_.compact_s += compact_s;
    timings_.steps += timings_on_ ? 1 : 0;
    return absl::OkStatus();
  }

  absl::Status ReadDensity(std::vector<uint32_t>* counts) const override {
    DensityRegion all;
    all.hi[0] = cells_.nx();
    all.hi[1] = cells_.ny();
    all.hi[2] = cells_.nz();
    return ReadDensityRegion(all, counts);
  }

  absl::Status ReadDensityRegion(const DensityRegion& region,
                                 std::vector<uint32_t>* counts) const override {
    const int n[3] = {cells_.nx(), cells_.ny(), cells_.nz()};
    int out[3];
    for (int a = 0; a < 3; ++a) {
      if (region.factor < 1 || region.lo[a] < 0 || region.hi[a] > n[a] ||
          region.lo[a] >= region.hi[a]) {
        return absl::InvalidArgumentError(absl::StrCat(
            "density region: axis ", a, " [", region.lo[a], ", ", region.hi[a], ") factor ",
            region.factor, " is empty or outside [0, ", n[a], ")"));
      }
      out[a] = (region.hi[a] - region.lo[a] + region.factor - 1) / region.factor;
    }
    SMOKE_GL_RETURN_IF_ERROR(context_->MakeCurrent());
    const size_t cells = static_cast<size_t>(out[0]) * static_cast<size_t>(out[1]) *
                         static_cast<size_t>(out[2]);
    if (output_.bytes() < cells * sizeof(uint32_t)) {
      SMOKE_GL_RETURN_IF_ERROR(Assign(GlBuffer::Create(cells * sizeof(uint32_t)), &output_));
    }
    StepParams p = params_block_;
    p.region_lo_x = region.lo[0];
    p.region_lo_y = region.lo[1];
    p.region_lo_z = region.lo[2];
    p.region_hi_x = region.hi[0];
    p.region_hi_y = region.hi[1];
    p.region_hi_z = region.hi[2];
    p.region_factor = region.factor;
    p.out_nx = out[0];
    p.out_ny = out[1];
    p.out_nz = out[2];
    SMOKE_GL_RETURN_IF_ERROR(uniforms_.Write(0, &p, sizeof(p)));
    uniforms_.BindUniform(SMOKE_UBO_STEP);
    grid_.BindStorage(SMOKE_SSBO_GRID);
    cell_types_.BindStorage(SMOKE_SSBO_CELL_TYPES);
    output_.BindStorage(SMOKE_SSBO_OUTPUT);
    gather_.Use();
    SMOKE_GL_RETURN_IF_ERROR(gather_.Dispatch(cells));
    counts->resize(cells);
    return output_.Read(0, cells * sizeof(uint32_t), counts->data());
  }

  absl::Status ReadParticles(ParticleSet* out) const override {
    SMOKE_GL_RETURN_IF_ERROR(context_->MakeCurrent());
    const auto n = static_cast<size_t>(count_);
    std::vector<float> packed(4 * n);
    out->clear();
    out->id.resize(n);
    SMOKE_GL_RETURN_IF_ERROR(particles_.Read(0, n * kParticleBytes, packed.data()));
    SMOKE_GL_RETURN_IF_ERROR(ids_.Read(0, n * sizeof(uint32_t), out->id.data()));
    out->x.resize(n);
    out->y.resize(n);
    out->z.resize(n);
    out->heat.resize(n);
    for (size_t i = 0; i < n; ++i) {
      out->x[i] = packed[4 * i];
      out->y[i] = packed[4 * i + 1];
      out->z[i] = packed[4 * i + 2];
      out->heat[i] = packed[4 * i + 3];
    }
    return absl::OkStatus();
  }

  absl::Status SetParticles(const ParticleSet& particles) override {
    SMOKE_GL_RETURN_IF_ERROR(sim::CheckParticles(cells_, particles));
    SMOKE_GL_RETURN_IF_ERROR(context_->MakeCurrent());
    const auto n = static_cast<int64_t>(particles.size());
    SMOKE_GL_RETURN_IF_ERROR(Reserve(n));
    SMOKE_GL_RETURN_IF_ERROR(Upload(particles, 0));
    const Counters zero{};
    SMOKE_GL_RETURN_IF_ERROR(counters_.Write(0, &zero, sizeof(zero)));
    count_ = n;
    exited_ = 0;
    steps_ = 0;
    if (cells_.version() != cells_version_ || cells_.flow_version() != flow_version_) {
      SMOKE_GL_RETURN_IF_ERROR(UploadCellTypes());
    }
    return RebuildGrid();
  }

  sim::SolverCounters counters() const override { return {exited_, steps_}; }

  absl::Status RestoreParticles(const ParticleSet& particles,
                                const sim::SolverCounters& counters) override {
    SMOKE_GL_RETURN_IF_ERROR(SetParticles(particles));
    // The compaction reads the exited count back from this buffer: it carries on from here.
    Counters device{};
    device.exited = static_cast<uint32_t>(counters.exited);
    SMOKE_GL_RETURN_IF_ERROR(counters_.Write(0, &device, sizeof(device)));
    exited_ = counters.exited;
    steps_ = counters.moves;
    return absl::OkStatus();
  }

  void EnablePhaseTimings(bool on) override { timings_on_ = on; }
  PhaseTimings phase_timings() const override { return timings_; }
  void ResetPhaseTimings() override { timings_ = PhaseTimings{}; }

 private:
  static absl::Status Assign(absl::StatusOr<GlBuffer> made, GlBuffer* to) {
    if (!made.ok()) return made.status();
    *to = *std::move(made);
    return absl::OkStatus();
  }
  static absl::Status Load(absl::string_view path, const ShaderDefines& defines,
                           ComputeProgram* to) {
    absl::StatusOr<ComputeProgram> program = ComputeProgram::Load(path, defines);
    if (!program.ok()) return program.status();
    *to = *std::move(program);
    return absl::OkStatus();
  }

  // Binds every buffer at its slot (sim_bindings.h); the shaders use the ones they declare.
  void BindAll() const {
    uniforms_.BindUniform(SMOKE_UBO_STEP);
    particles_.BindStorage(SMOKE_SSBO_PARTICLES);
    ids_.BindStorage(SMOKE_SSBO_IDS);
    grid_.BindStorage(SMOKE_SSBO_GRID);
    cell_types_.BindStorage(SMOKE_SSBO_CELL_TYPES);
    attraction_.BindStorage(SMOKE_SSBO_ATTRACTION);
    samples_.BindStorage(SMOKE_SSBO_SAMPLES);
    keep_.BindStorage(SMOKE_SSBO_KEEP);
    prefix_.BindStorage(SMOKE_SSBO_PREFIX);
    block_sums_.BindStorage(SMOKE_SSBO_BLOCK_SUMS);
    counters_.BindStorage(SMOKE_SSBO_COUNTERS);
    particles_out_.BindStorage(SMOKE_SSBO_PARTICLES_OUT);
    ids_out_.BindStorage(SMOKE_SSBO_IDS_OUT);
  }

  // Dispatches `program` over `invocations` with particles [first, count).
  absl::Status Run(const ComputeProgram& program, int64_t first, int64_t count,
                   int64_t invocations) {
    params_block_.first_particle = static_cast<int>(first);
    params_block_.particle_count = static_cast<int>(count);
    SMOKE_GL_RETURN_IF_ERROR(uniforms_.Write(0, &params_block_, sizeof(params_block_)));
    program.Use();
    return program.Dispatch(static_cast<uint64_t>(invocations));
  }

  // Places the births of `plan` at particles [at, at + plan.total()): emit.comp, one dispatch
  // per burst (a plan has a burst per burning fire, a handful).
  absl::Status Emit(const EmissionPlan& plan, int64_t at) {
    BindAll();
    params_block_.rng_seed_lo = static_cast<uint32_t>(plan.seed);
    params_block_.rng_seed_hi = static_cast<uint32_t>(plan.seed >> 32);
    params_block_.rng_a = static_cast<uint32_t>(plan.step);
    for (const EmissionPlan::Burst& burst : plan.bursts) {
      if (burst.count == 0) continue;
      params_block_.rng_b = burst.stream;
      params_block_.emit_first_id = burst.first_id;
      params_block_.emit_x_m = burst.x_m;
      params_block_.emit_z_m = burst.z_m;
      params_block_.emit_base_y_m = burst.base_y_m;
      params_block_.emit_half_side_m = burst.half_side_m;
      params_block_.emit_column_m = burst.column_m;
      SMOKE_GL_RETURN_IF_ERROR(Run(emit_, at, at + burst.count, burst.count));
      at += burst.count;
    }
    return absl::OkStatus();
  }

  absl::Status Splat(int64_t first, int64_t count) {
    BindAll();
    return Run(splat_, first, count, count - first);
  }

  // Clears the grid and counts every particle.
  absl::Status RebuildGrid() {
    BindAll();
    SMOKE_GL_RETURN_IF_ERROR(Run(clear_, 0, 0, cells_.padded_cells()));
    return Run(splat_, 0, count_, count_);
  }

  // Words per padded cell of the cell-types buffer: the type, the cell flow's three moves (the
  // vent flow plus the compression flow), the ceiling jet's two.
  size_t TypeWords() const { return JetWord() + (cells_.has_ceiling_jet() ? 2 : 0); }
  size_t JetWord() const { return cells_.has_outflow() ? 4 : 1; }

  // Uploads the cell types and picks the update variant for them.
  absl::Status UploadCellTypes() {
    const size_t padded = cells_.types().size();
    std::vector<uint32_t> types(TypeWords() * padded);
    bool open = false;
    for (size_t i = 0; i < padded; ++i) {
      types[i] = static_cast<uint32_t>(cells_.types()[i]);
      open = open || cells_.types()[i] == CellType::kOpen;
    }
    if (cells_.has_outflow()) {
      // The same float products the CPU solvers form (v * dt), so the moves agree bit for bit.
      const auto dt = static_cast<float>(params_.dt_s);
      for (size_t i = 0; i < padded; ++i) {
        const float* v = cells_.OutflowVelocity(static_cast<int64_t>(i));
        types[padded + i] = std::bit_cast<uint32_t>(v[0] * dt);
        types[2 * padded + i] = std::bit_cast<uint32_t>(v[1] * dt);
        types[3 * padded + i] = std::bit_cast<uint32_t>(v[2] * dt);
      }
    }
    if (cells_.has_ceiling_jet()) {
      const auto dt = static_cast<float>(params_.dt_s);
      const size_t word = JetWord();
      for (size_t i = 0; i < padded; ++i) {
        const float* v = cells_.CeilingJetVelocity(static_cast<int64_t>(i));
        types[word * padded + i] = std::bit_cast<uint32_t>(v[0] * dt);
        types[(word + 1) * padded + i] = std::bit_cast<uint32_t>(v[1] * dt);
      }
    }
    bool obstacles = false;  // a solid cell in the interior (the halo is all solid or open)
    for (int k = 0; k < cells_.nz() && !obstacles; ++k) {
      for (int j = 0; j < cells_.ny() && !obstacles; ++j) {
        for (int i = 0; i < cells_.nx() && !obstacles; ++i) {
          obstacles = cells_.Type(cells_.Index(i, j, k)) != CellType::kFree;
        }
      }
    }
    SMOKE_GL_RETURN_IF_ERROR(cell_types_.Write(0, types.data(), types.size() * sizeof(uint32_t)));
    if (tables_.relative_heat) {
      const std::vector<uint32_t> free = cells_.FreeCellsPerLayer();
      const size_t offset = (2 * padded + 2 * free.size()) * sizeof(uint32_t);
      SMOKE_GL_RETURN_IF_ERROR(grid_.Write(offset, free.data(), free.size() * sizeof(uint32_t)));
    }
    has_openings_ = open;
    has_obstacles_ = obstacles;
    ComputeProgram& variant = update_programs_[open ? 1 : 0][obstacles ? 1 : 0];
    if (variant.name().empty()) {
      const ShaderDefines defines = {
          {"SMOKE_SAMPLE_COUNT", absl::StrCat(tables_.sample_count)},
          {"SMOKE_NO_FLUX_WALLS", tables_.no_flux_walls ? "1" : "0"},
          {"SMOKE_MIRROR_WALLS", tables_.mirror_walls ? "1" : "0"},
          {"SMOKE_HAS_OPENINGS", open ? "1" : "0"},
          {"SMOKE_HAS_OUTFLOW", cells_.has_outflow() ? "1" : "0"},
          {"SMOKE_HAS_CEILING_JET", cells_.has_ceiling_jet() ? "1" : "0"},
          {"SMOKE_JET_WORD", absl::StrCat(JetWord())},
          {"SMOKE_RELATIVE_HEAT", tables_.relative_heat ? "1" : "0"},
          {"SMOKE_HAS_OBSTACLES", obstacles ? "1" : "0"}};
      SMOKE_GL_RETURN_IF_ERROR(Load("sim/particle_update.comp", defines, &variant));
    }
    cells_version_ = cells_.version();
    flow_version_ = cells_.flow_version();
    return absl::OkStatus();
  }

  // Grows the per-particle buffers to hold `needed` particles, keeping the first count_.
  absl::Status Reserve(int64_t needed) {
    if (needed <= capacity_) return absl::OkStatus();
    int64_t capacity = std::max<int64_t>(capacity_, 1024);
    while (capacity < needed) capacity *= 2;
    const auto cap = static_cast<size_t>(capacity);
    const auto kept = static_cast<size_t>(count_);
    GlBuffer particles, ids;
    SMOKE_GL_RETURN_IF_ERROR(Assign(GlBuffer::Create(cap * kParticleBytes), &particles));
    SMOKE_GL_RETURN_IF_ERROR(Assign(GlBuffer::Create(cap * sizeof(uint32_t)), &ids));
    if (capacity_ > 0) {
      SMOKE_GL_RETURN_IF_ERROR(particles.CopyFrom(particles_, kept * kParticleBytes));
      SMOKE_GL_RETURN_IF_ERROR(ids.CopyFrom(ids_, kept * sizeof(uint32_t)));
    }
    GlBuffer particles_out, ids_out, keep, prefix, block_sums;
    SMOKE_GL_RETURN_IF_ERROR(Assign(GlBuffer::Create(cap * kParticleBytes), &particles_out));
    SMOKE_GL_RETURN_IF_ERROR(Assign(GlBuffer::Create(cap * sizeof(uint32_t)), &ids_out));
    SMOKE_GL_RETURN_IF_ERROR(Assign(GlBuffer::Create(cap * sizeof(uint32_t)), &keep));
    SMOKE_GL_RETURN_IF_ERROR(Assign(GlBuffer::Create(cap * sizeof(uint32_t)), &prefix));
    SMOKE_GL_RETURN_IF_ERROR(Assign(
        GlBuffer::Create(ComputeProgram::LaunchedGroups(cap) * sizeof(uint32_t)), &block_sums));
    particles_ = std::move(particles);
    ids_ = std::move(ids);
    particles_out_ = std::move(particles_out);
    ids_out_ = std::move(ids_out);
    keep_ = std::move(keep);
    prefix_ = std::move(prefix);
    block_sums_ = std::move(block_sums);
    capacity_ = capacity;
    return absl::OkStatus();
  }

  // Writes `p` into the particle buffers from index `at`.
  absl::Status Upload(const ParticleSet& p, int64_t at) {
    const size_t n = p.size();
    staging_.resize(4 * n);
    for (size_t i = 0; i < n; ++i) {
      staging_[4 * i] = p.x[i];
      staging_[4 * i + 1] = p.y[i];
      staging_[4 * i + 2] = p.z[i];
      staging_[4 * i + 3] = p.heat[i];
    }
    const auto first = static_cast<size_t>(at);
    SMOKE_GL_RETURN_IF_ERROR(
        particles_.Write(first * kParticleBytes, staging_.data(), n * kParticleBytes));
    return ids_.Write(first * sizeof(uint32_t), p.id.data(), n * sizeof(uint32_t));
  }

  const CellMap& cells_;
  const ModelParams params_;
  const ModelTables tables_;
  std::unique_ptr<gl::EglContext> context_;

  ComputeProgram clear_, splat_, scan_, block_sums_program_, scatter_, gather_, emit_;
  ComputeProgram update_programs_[2][2];  // [has open cells][has interior solid cells]
  GlBuffer particles_, ids_, particles_out_, ids_out_, keep_, prefix_, block_sums_;
  GlBuffer grid_, cell_types_, attraction_, samples_, uniforms_, counters_;
  mutable GlBuffer output_;  // read-back scratch
  StepParams params_block_{};
  uint64_t steps_ = 0;  // Step calls that moved particles: the turbulent kicks' counter
  std::vector<float> staging_;

  int64_t capacity_ = 0;
  int64_t count_ = 0;
  int64_t exited_ = 0;
  uint64_t cells_version_ = ~uint64_t{0};
  uint64_t flow_version_ = ~uint64_t{0};  // of the flow words uploaded with the cell types
  bool has_openings_ = true;
  bool has_obstacles_ = true;
  bool timings_on_ = false;
  PhaseTimings timings_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<GpuSolver>> GpuSolver::Create(const CellMap& cells,
                                                             const ModelParams& params,
                                                             const GpuOptions& options) {
  if (cells.padded_cells() > int64_t{1} << 31) {
    return absl::ResourceExhaustedError("gpu backend: grid too large for 32-bit indices");
  }
  // The limits the simulation shaders rely on (sim_bindings.h): a device below them is skipped.
  gl::EglOptions egl = options.egl;
  egl.compute = gl::ComputeRequirements{SMOKE_WORKGROUP_SIZE, SMOKE_WORKGROUP_SIZE, 8,
                                        SMOKE_SSBO_BINDINGS_USED};
  absl::StatusOr<std::unique_ptr<gl::EglContext>> context = gl::EglContext::Create(egl);
  if (!context.ok()) return context.status();
  auto solver = std::make_unique<GlesSolver>(cells, params, *std::move(context));
  SMOKE_GL_RETURN_IF_ERROR(solver->Init(options.initial_capacity));
  return solver;
}

}  // namespace smoke::gpu
