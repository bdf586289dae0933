// bench_sim: how fast the solver backends step, in particle-steps per second (Google
// Benchmark's items/s), and the headline figure: the optimised cpu backend's speedup over the
// reference.
//
// Every case is one closed room (no openings, no fires, cells of 0.1 m) filled with N particles
// by a counter-based hash, uniformly inside a box under the ceiling sized for about 2 rho0
// (16 particles per cell): full floor plan and as many layers as needed, at most the upper half
// of the room (denser when N does not fit), or a centred square patch one layer thick when even
// one full layer would be thinner. Heat is uniform in [0, 1). So the particles are a smoke layer
// that keeps moving; none can leave, so N stays constant. One untimed step first (the cpu
// backend sorts on it); then each iteration is Solver::Step with no births.
//
//   bench_sim [--csv FILE] [--benchmark_min_time=0.2] [--benchmark_filter=REGEX] ...
//
// After the runs a table of the speedups cpu / reference per (grid, particles, sample levels)
// is printed. --csv FILE writes one row per case that ran, with the header
//   backend,threads,grid,particles,levels,iterations,ms_per_step,particle_steps_per_s,speedup
// (threads 0 = all cores; speedup = particle_steps_per_s over the reference's for the same grid,
// particles and levels, empty where the reference did not run). Google Benchmark's own
// --benchmark_out=FILE still works, but its CSV starts with context lines that are not CSV.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "benchmark/benchmark.h"
#include "server/report/csv_writer.h"
#include "server/sim/cell_map.h"
#include "rng/counter_rng.h"
#include "server/sim/model_params.h"
#include "server/sim/particle_set.h"
#include "server/sim/solver.h"
#include "smoke/v1/scenario.pb.h"

namespace {

using smoke::sim::CellMap;
using smoke::sim::ParticleSet;

constexpr double kCellSizeM = 0.1;
constexpr double kFillParticlesPerCell = 16.0;  // 2 rho0 at the default rho0 = 8

struct Grid {
  int nx, ny, nz;
  std::string Name() const { return absl::StrCat(nx, "x", ny, "x", nz); }
};

struct Case {
  smoke::v1::Backend backend;
  int threads;  // cpu only; 0 = all cores
  Grid grid;
  int64_t particles;
  int levels;

  std::string BackendName() const {
    if (backend == smoke::v1::BACKEND_REFERENCE) return "reference";
    return threads == 0 ? "cpu" : absl::StrCat("cpu", threads, "t");
  }
  std::string Name() const {
    return absl::StrCat(BackendName(), "/", grid.Name(), "/particles:", particles,
                        "/levels:", levels);
  }
};

// The particle box, in cells: [i0, i0 + sx) x [j0, ny) x [k0, k0 + sz).
struct FillBox {
  int i0, j0, k0, sx, sy, sz;
};

FillBox ChooseFillBox(const Grid& g, int64_t particles) {
  const double per_layer = kFillParticlesPerCell * g.nx * g.nz;
  const int layers = std::clamp(static_cast<int>(std::lround(particles / per_layer)), 1,
                                g.ny / 2);
  if (layers > 1 || particles >= per_layer) {
    return {0, g.ny - layers, 0, g.nx, layers, g.nz};
  }
  const int side = std::clamp(
      static_cast<int>(std::lround(std::sqrt(particles / kFillParticlesPerCell))), 1,
      std::min(g.nx, g.nz));
  return {(g.nx - side) / 2, g.ny - 1, (g.nz - side) / 2, side, 1, side};
}

ParticleSet FillParticles(const CellMap& cells, const Grid& g, int64_t n) {
  const FillBox box = ChooseFillBox(g, n);
  const auto h = static_cast<float>(kCellSizeM);
  ParticleSet set;
  set.reserve(static_cast<size_t>(n));
  for (int64_t p = 0; p < n; ++p) {
    const auto id = static_cast<uint32_t>(p);
    const auto draw = [&](uint32_t d) {
      return smoke::rng::UnitFloat(smoke::rng::CounterHash(/*seed=*/7, 0, id, d));
    };
    float x = (static_cast<float>(box.i0) + draw(0) * static_cast<float>(box.sx)) * h;
    float y = (static_cast<float>(box.j0) + draw(1) * static_cast<float>(box.sy)) * h;
    float z = (static_cast<float>(box.k0) + draw(2) * static_cast<float>(box.sz)) * h;
    if (cells.TypeAt(x, y, z) != smoke::sim::CellType::kFree) {
      // Rounding put it on the box's far face: use the middle of the box's first cell.
      x = (static_cast<float>(box.i0) + 0.5f) * h;
      y = (static_cast<float>(box.j0) + 0.5f) * h;
      z = (static_cast<float>(box.k0) + 0.5f) * h;
    }
    set.push_back(x, y, z, draw(3), id);
  }
  return set;
}

void BM_Step(benchmark::State& state, Case c) {
  smoke::v1::Room room;
  room.set_name("bench");
  room.mutable_size_m()->set_x(c.grid.nx * kCellSizeM);
  room.mutable_size_m()->set_y(c.grid.ny * kCellSizeM);
  room.mutable_size_m()->set_z(c.grid.nz * kCellSizeM);
  room.set_cell_size_m(kCellSizeM);
  absl::StatusOr<CellMap> cells = CellMap::Build(room);
  if (!cells.ok()) {
    state.SkipWithError(std::string(cells.status().message()).c_str());
    return;
  }
  if (cells->nx() != c.grid.nx || cells->ny() != c.grid.ny || cells->nz() != c.grid.nz) {
    state.SkipWithError("room discretised to an unexpected grid");
    return;
  }
  smoke::v1::SimSettings settings;
  settings.set_sample_levels(c.levels);
  absl::StatusOr<smoke::sim::ModelParams> params =
      smoke::sim::ModelParams::FromSettings(settings);
  if (!params.ok()) {
    state.SkipWithError(std::string(params.status().message()).c_str());
    return;
  }
  absl::StatusOr<std::unique_ptr<smoke::sim::Solver>> solver = smoke::sim::CreateSolver(
      c.backend, *cells, *params, smoke::sim::SolverOptions(c.threads));
  if (!solver.ok()) {
    state.SkipWithError(std::string(solver.status().message()).c_str());
    return;
  }
  absl::Status status = (*solver)->SetParticles(FillParticles(*cells, c.grid, c.particles));
  const smoke::sim::EmissionPlan no_births;
  if (status.ok()) status = (*solver)->Step(no_births);  // untimed warm-up
  if (!status.ok()) {
    state.SkipWithError(std::string(status.message()).c_str());
    return;
  }

  for (auto _ : state) {
    status = (*solver)->Step(no_births);
    if (!status.ok()) {
      state.SkipWithError(std::string(status.message()).c_str());
      break;
    }
  }
  state.SetItemsProcessed(state.iterations() * (*solver)->alive());
}

// The console table, plus the results of every case, kept for the speedup table and the CSV.
class SpeedupReporter : public benchmark::ConsoleReporter {
 public:
  struct Result {
    int64_t iterations = 0;
    double seconds = 0.0;       // real time over all iterations
    double particle_steps = 0.0;
    double rate() const { return seconds > 0.0 ? particle_steps / seconds : 0.0; }
  };

  using ConsoleReporter::ConsoleReporter;

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.error_occurred || run.run_type != Run::RT_Iteration) continue;
      const auto items = run.counters.find("items_per_second");
      if (items == run.counters.end()) continue;
      // Repetitions accumulate: the rate is then the mean over all of them.
      Result& r = results_[run.run_name.function_name];
      r.iterations += run.iterations;
      r.seconds += run.real_accumulated_time;
      r.particle_steps += items->second.value * run.real_accumulated_time;
    }
  }

  // The result of the case named `name`, or nullptr if it did not run.
  const Result* Find(const std::string& name) const {
    const auto it = results_.find(name);
    return it == results_.end() ? nullptr : &it->second;
  }
  double RateOf(const std::string& name) const {
    const Result* r = Find(name);
    return r == nullptr ? 0.0 : r->rate();
  }

 private:
  std::map<std::string, Result> results_;
};

std::string Rate(double r) { return r > 0.0 ? absl::StrFormat("%.3g", r) : "-"; }
std::string Ratio(double a, double b) {
  return a > 0.0 && b > 0.0 ? absl::StrFormat("%.2fx", a / b) : "-";
}

void PrintSpeedups(const SpeedupReporter& reporter, const std::vector<Case>& cases) {
  std::vector<std::string> rows;
  for (const Case& c : cases) {
    if (c.backend != smoke::v1::BACKEND_REFERENCE) continue;
    Case cpu = c;
    cpu.backend = smoke::v1::BACKEND_CPU;
    cpu.threads = 0;
    Case cpu1 = cpu;
    cpu1.threads = 1;
    const double ref = reporter.RateOf(c.Name());
    const double all = reporter.RateOf(cpu.Name());
    const double one = reporter.RateOf(cpu1.Name());
    if (ref == 0.0 && all == 0.0 && one == 0.0) continue;  // filtered out
    rows.push_back(absl::StrFormat("%-12s %9d %6d %11s %11s %11s %9s %9s\n", c.grid.Name(),
                                   c.particles, c.levels, Rate(ref), Rate(all), Rate(one),
                                   Ratio(all, ref), Ratio(one, ref)));
  }
  if (rows.empty()) return;
  std::cout << "\nSpeedup of the cpu backend over the reference (particle-steps/s; cpu = all "
               "cores, cpu1t = 1 thread):\n";
  std::cout << absl::StreamFormat("%-12s %9s %6s %11s %11s %11s %9s %9s\n", "grid",
                                  "particles", "levels", "reference", "cpu", "cpu1t",
                                  "cpu/ref", "cpu1t/ref");
  for (const std::string& row : rows) std::cout << row;
}

Case ReferenceOf(Case c) {
  c.backend = smoke::v1::BACKEND_REFERENCE;
  c.threads = 1;
  return c;
}

absl::StatusOr<smoke::report::CsvWriter> OpenCsv(const std::string& path) {
  return smoke::report::CsvWriter::Open(
      path, {"backend", "threads", "grid", "particles", "levels", "iterations", "ms_per_step",
             "particle_steps_per_s", "speedup"});
}

absl::Status WriteCsv(const SpeedupReporter& reporter, const std::vector<Case>& cases,
                      smoke::report::CsvWriter* csv) {
  for (const Case& c : cases) {
    const SpeedupReporter::Result* r = reporter.Find(c.Name());
    if (r == nullptr || r->iterations == 0) continue;
    const double ref = reporter.RateOf(ReferenceOf(c).Name());
    absl::Status status = csv->WriteRow(
        {c.backend == smoke::v1::BACKEND_REFERENCE ? "reference" : "cpu",
         absl::StrCat(c.backend == smoke::v1::BACKEND_REFERENCE ? 1 : c.threads), c.grid.Name(),
         absl::StrCat(c.particles), absl::StrCat(c.levels), absl::StrCat(r->iterations),
         absl::StrFormat("%.4f", 1e3 * r->seconds / static_cast<double>(r->iterations)),
         absl::StrFormat("%.4g", r->rate()),
         ref > 0.0 ? absl::StrFormat("%.3f", r->rate() / ref) : ""});
    if (!status.ok()) return status;
  }
  return csv->Close();
}

// Takes "--csv FILE" / "--csv=FILE" out of the arguments; returns FILE ("" if absent).
std::string TakeCsvFlag(std::vector<std::string>* args) {
  std::string file;
  std::vector<std::string> rest;
  for (size_t i = 0; i < args->size(); ++i) {
    const std::string& arg = (*args)[i];
    if (arg == "--csv" && i + 1 < args->size()) {
      file = (*args)[++i];
    } else if (absl::StartsWith(arg, "--csv=")) {
      file = arg.substr(6);
    } else {
      rest.push_back(arg);
    }
  }
  *args = std::move(rest);
  return file;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Case> cases;
  for (const Grid& grid : {Grid{40, 30, 40}, Grid{100, 50, 100}}) {
    for (const int64_t n : {int64_t{10'000}, int64_t{100'000}, int64_t{1'000'000}}) {
      for (const int levels : {1, 2, 3}) {
        cases.push_back({smoke::v1::BACKEND_REFERENCE, 1, grid, n, levels});
        cases.push_back({smoke::v1::BACKEND_CPU, 0, grid, n, levels});
        cases.push_back({smoke::v1::BACKEND_CPU, 1, grid, n, levels});
      }
    }
  }
  for (const Case& c : cases) {
    benchmark::internal::Benchmark* b = benchmark::RegisterBenchmark(c.Name().c_str(), BM_Step, c);
    b->Unit(benchmark::kMillisecond)->UseRealTime();
    // The reference takes ~0.15 s per step at 1M particles: a few steps are plenty.
    if (c.backend == smoke::v1::BACKEND_REFERENCE && c.particles >= 1'000'000) b->Iterations(3);
  }

  std::vector<std::string> args(argv, argv + argc);
  const std::string csv_path = TakeCsvFlag(&args);
  std::vector<char*> arg_ptrs;
  for (std::string& a : args) arg_ptrs.push_back(a.data());
  int new_argc = static_cast<int>(arg_ptrs.size());
  arg_ptrs.push_back(nullptr);
  benchmark::Initialize(&new_argc, arg_ptrs.data());
  if (benchmark::ReportUnrecognizedArguments(new_argc, arg_ptrs.data())) return 2;

  const auto options = static_cast<benchmark::ConsoleReporter::OutputOptions>(
      benchmark::ConsoleReporter::OO_Tabular |
      (isatty(STDOUT_FILENO) ? benchmark::ConsoleReporter::OO_Color : 0));
  // Opened first, so that a bad path fails before the runs rather than after them.
  std::optional<smoke::report::CsvWriter> csv;
  if (!csv_path.empty()) {
    absl::StatusOr<smoke::report::CsvWriter> opened = OpenCsv(csv_path);
    if (!opened.ok()) {
      std::cerr << "bench_sim: " << opened.status().message() << "\n";
      return 2;
    }
    csv.emplace(*std::move(opened));
  }
  SpeedupReporter reporter(options);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  PrintSpeedups(reporter, cases);
  if (csv.has_value()) {
    if (absl::Status status = WriteCsv(reporter, cases, &*csv); !status.ok()) {
      std::cerr << "bench_sim: " << status.message() << "\n";
      return 1;
    }
    std::cout << "wrote " << csv_path << "\n";
  }
  return 0;
}
