// bench_gpu: how fast the GPU backend steps, in particle-steps per second, split into its
// parts (splat: counting particles into the grid; update: the 46-sample move; compaction:
// removing exited particles), in one table with the CPU backends on the same rooms.
//
//   bench_gpu [--max_particles=1000000] [--steps=5] [--threads=0] [--reference] [--csv FILE]
//
// Cases: 100k, 1M and 10M particles (those up to --max_particles). Each room has cells of
// 0.1 m, a floor plan of L x L cells and 30 cell layers (3 m); the particles fill its upper half
// at 16 per cell (2 rho0) by a counter-based hash, heat uniform in [0, 1), so they are a smoke
// layer that keeps moving. A small open vent in a floor corner keeps the compaction in play
// (rooms without open cells skip it). One untimed step first; then --steps steps timed as a
// whole (particle_steps_per_s) and --steps more with glFinish between the parts (the split;
// the finishes cost some overlap, so the parts add up to a little more than the whole).
// --csv FILE writes the table with the header
//   backend,renderer,particles,grid,steps,ms_per_step,particle_steps_per_s,splat_ms,update_ms,compact_ms
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/gpu/gpu_solver.h"
#include "server/report/csv_writer.h"
#include "server/sim/cell_map.h"
#include "rng/counter_rng.h"
#include "server/sim/model_params.h"
#include "server/sim/solver.h"
#include "smoke/v1/scenario.pb.h"

ABSL_FLAG(int64_t, max_particles, 1'000'000, "largest case to run (100k, 1M, 10M)");
ABSL_FLAG(int, steps, 5, "timed steps per case (twice: whole, then split)");
ABSL_FLAG(int, threads, 0, "cpu backend threads; 0 = all cores");
ABSL_FLAG(bool, reference, false, "also run the reference backend (slow)");
ABSL_FLAG(bool, cpu, true, "also run the cpu backend");
ABSL_FLAG(std::string, csv, "", "write the table to this CSV file");

namespace {

using smoke::sim::CellMap;
using smoke::sim::ParticleSet;

constexpr double kCellSizeM = 0.1;
constexpr int kLayers = 30;
constexpr double kFillPerCell = 16.0;

struct Row {
  std::string backend;
  std::string renderer;
  int64_t particles = 0;
  std::string grid;
  int steps = 0;
  double ms_per_step = 0.0;
  double splat_ms = -1.0;  // per step; < 0: not measured
  double update_ms = -1.0;
  double compact_ms = -1.0;
  double PerSecond() const { return static_cast<double>(particles) / (ms_per_step * 1e-3); }
};

smoke::v1::Room MakeRoom(int64_t particles, int* side) {
  const double cells = static_cast<double>(particles) / kFillPerCell;
  *side = std::max(8, static_cast<int>(std::ceil(std::sqrt(cells / (kLayers / 2)))));
  smoke::v1::Room room;
  room.set_name("bench");
  room.mutable_size_m()->set_x(*side * kCellSizeM);
  room.mutable_size_m()->set_y(kLayers * kCellSizeM);
  room.mutable_size_m()->set_z(*side * kCellSizeM);
  room.set_cell_size_m(kCellSizeM);
  smoke::v1::Opening* vent = room.add_openings();
  vent->set_name("floor-vent");
  vent->set_kind(smoke::v1::OPENING_KIND_VENT);
  vent->set_wall(smoke::v1::WALL_FLOOR);
  vent->set_u_min_m(0.0);
  vent->set_u_max_m(0.3);
  vent->set_v_min_m(0.0);
  vent->set_v_max_m(0.3);
  vent->set_open(true);
  return room;
}

ParticleSet Fill(int64_t n, int side) {
  ParticleSet p;
  p.reserve(static_cast<size_t>(n));
  const float width = static_cast<float>(side * kCellSizeM);
  const float y0 = static_cast<float>(kLayers / 2 * kCellSizeM);
  const float height = static_cast<float>(kLayers / 2 * kCellSizeM);
  for (int64_t i = 0; i < n; ++i) {
    const auto id = static_cast<uint32_t>(i);
    auto u = [&](uint32_t draw) {
      return 0.001f + 0.998f * smoke::rng::UnitFloat(smoke::rng::CounterHash(11, id, 0, draw));
    };
    p.push_back(u(0) * width, y0 + u(1) * height, u(2) * width, u(3), id);
  }
  return p;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

absl::Status Run(std::vector<Row>* rows) {
  const int steps = std::max(1, absl::GetFlag(FLAGS_steps));
  for (int64_t n : {int64_t{100'000}, int64_t{1'000'000}, int64_t{10'000'000}}) {
    if (n > absl::GetFlag(FLAGS_max_particles)) break;
    int side = 0;
    const smoke::v1::Room room = MakeRoom(n, &side);
    absl::StatusOr<CellMap> cells = CellMap::Build(room);
    if (!cells.ok()) return cells.status();
    smoke::sim::ModelParams params;
    params.particle_budget = n;
    const ParticleSet state = Fill(n, side);
    const std::string grid = absl::StrCat(side, "x", kLayers, "x", side);

    // GPU: the whole step, then the split.
    {
      absl::StatusOr<std::unique_ptr<smoke::gpu::GpuSolver>> gpu =
          smoke::gpu::GpuSolver::Create(*cells, params);
      if (!gpu.ok()) return gpu.status();
      smoke::gpu::GpuSolver& solver = **gpu;
      if (absl::Status st = solver.SetParticles(state); !st.ok()) return st;
      if (absl::Status st = solver.Step({}); !st.ok()) return st;
      smoke::gpu::DensityRegion one_cell;  // a one-value read-back waits for the GPU
      one_cell.hi[0] = one_cell.hi[1] = one_cell.hi[2] = 1;
      std::vector<uint32_t> sink;
      const auto start = std::chrono::steady_clock::now();
      for (int s = 0; s < steps; ++s) {
        if (absl::Status st = solver.Step({}); !st.ok()) return st;
      }
      if (absl::Status st = solver.ReadDensityRegion(one_cell, &sink); !st.ok()) return st;
      Row row{"gpu", solver.renderer(), n, grid, steps, Seconds(start) * 1e3 / steps};
      solver.EnablePhaseTimings(true);
      solver.ResetPhaseTimings();
      for (int s = 0; s < steps; ++s) {
        if (absl::Status st = solver.Step({}); !st.ok()) return st;
      }
      const smoke::gpu::PhaseTimings t = solver.phase_timings();
      row.splat_ms = t.splat_s * 1e3 / steps;
      row.update_ms = t.update_s * 1e3 / steps;
      row.compact_ms = t.compact_s * 1e3 / steps;
      rows->push_back(row);
      std::fprintf(stderr, "gpu %lld particles: %.1f ms/step\n", static_cast<long long>(n),
                   row.ms_per_step);
    }
    // CPU backends, the same state.
    std::vector<smoke::v1::Backend> cpu_backends;
    if (absl::GetFlag(FLAGS_cpu)) cpu_backends.push_back(smoke::v1::BACKEND_CPU);
    if (absl::GetFlag(FLAGS_reference) && n <= 1'000'000) {
      cpu_backends.push_back(smoke::v1::BACKEND_REFERENCE);
    }
    for (smoke::v1::Backend backend : cpu_backends) {
      absl::StatusOr<std::unique_ptr<smoke::sim::Solver>> solver = smoke::sim::CreateSolver(
          backend, *cells, params, smoke::sim::SolverOptions(absl::GetFlag(FLAGS_threads)));
      if (!solver.ok()) return solver.status();
      if (absl::Status st = (*solver)->SetParticles(state); !st.ok()) return st;
      if (absl::Status st = (*solver)->Step({}); !st.ok()) return st;
      const auto start = std::chrono::steady_clock::now();
      for (int s = 0; s < steps; ++s) {
        if (absl::Status st = (*solver)->Step({}); !st.ok()) return st;
      }
      const std::string threads = absl::GetFlag(FLAGS_threads) == 0
                                      ? std::string("all cores")
                                      : absl::StrCat(absl::GetFlag(FLAGS_threads), " threads");
      rows->push_back(Row{std::string((*solver)->name()), threads, n, grid, steps,
                          Seconds(start) * 1e3 / steps});
      std::fprintf(stderr, "%s %lld particles: %.1f ms/step\n", rows->back().backend.c_str(),
                   static_cast<long long>(n), rows->back().ms_per_step);
    }
  }
  return absl::OkStatus();
}

std::string Ms(double ms) { return ms < 0.0 ? "-" : absl::StrFormat("%.2f", ms); }

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Times the GPU backend's step (splat, 46-sample update, compaction) against the CPU "
      "backends on layers of 100k, 1M and 10M particles.\n"
      "  bench_gpu [--max_particles 1000000] [--steps 5] [--threads 0] [--reference] [--csv FILE]");
  absl::ParseCommandLine(argc, argv);
  if (absl::GetFlag(FLAGS_steps) < 1 || absl::GetFlag(FLAGS_max_particles) < 1 ||
      absl::GetFlag(FLAGS_threads) < 0) {
    std::fprintf(stderr, "bench_gpu: --steps and --max_particles must be >= 1, --threads >= 0\n");
    return 2;
  }
  std::vector<Row> rows;
  if (absl::Status st = Run(&rows); !st.ok()) {
    std::fprintf(stderr, "bench_gpu: %s\n", std::string(st.message()).c_str());
    return 1;
  }
  std::printf("%-9s %-40s %10s %-12s %10s %14s %9s %9s %10s\n", "backend", "device", "particles",
              "grid", "ms/step", "particle-st/s", "splat ms", "update ms", "compact ms");
  for (const Row& r : rows) {
    std::printf("%-9s %-40.40s %10lld %-12s %10.2f %14.3g %9s %9s %10s\n", r.backend.c_str(),
                r.renderer.c_str(), static_cast<long long>(r.particles), r.grid.c_str(),
                r.ms_per_step, r.PerSecond(), Ms(r.splat_ms).c_str(), Ms(r.update_ms).c_str(),
                Ms(r.compact_ms).c_str());
  }
  const std::string csv_path = absl::GetFlag(FLAGS_csv);
  if (!csv_path.empty()) {
    absl::StatusOr<smoke::report::CsvWriter> csv = smoke::report::CsvWriter::Open(
        csv_path, {"backend", "renderer", "particles", "grid", "steps", "ms_per_step",
                   "particle_steps_per_s", "splat_ms", "update_ms", "compact_ms"});
    if (!csv.ok()) {
      std::fprintf(stderr, "bench_gpu: %s\n", std::string(csv.status().message()).c_str());
      return 1;
    }
    for (const Row& r : rows) {
      absl::Status st = csv->WriteRow(
          {r.backend, r.renderer, absl::StrCat(r.particles), r.grid, absl::StrCat(r.steps),
           absl::StrFormat("%.3f", r.ms_per_step), absl::StrFormat("%.4g", r.PerSecond()),
           r.splat_ms < 0 ? "" : absl::StrFormat("%.3f", r.splat_ms),
           r.update_ms < 0 ? "" : absl::StrFormat("%.3f", r.update_ms),
           r.compact_ms < 0 ? "" : absl::StrFormat("%.3f", r.compact_ms)});
      if (!st.ok()) {
        std::fprintf(stderr, "bench_gpu: %s\n", std::string(st.message()).c_str());
        return 1;
      }
    }
    if (absl::Status st = csv->Close(); !st.ok()) {
      std::fprintf(stderr, "bench_gpu: %s\n", std::string(st.message()).c_str());
      return 1;
    }
  }
  return 0;
}
