// bench_pareto: cost against error of the model's settings. Sweeps cell size, dt, rho0
// (target_particles_per_cell), sample levels and backend on the FDS reference cases and scores
// every run twice: against FDS, and against a converged run of our own model (finer cells,
// smaller dt, more particles; cached under --out_dir). Prints one row per run, marks the runs on
// the Pareto front of each error (a run is dominated when another is no slower and no less
// accurate, and strictly better in one), says where the default settings sit, and writes
// --csv and --png (error against cost per simulated second, log x, the default in red).
//
// The default sweep is bounded for a 2-core machine: the closed room, 60 s, the default and the
// settings one factor at a time (cheaper ones: only a cheaper run can dominate the default; and
// one finer step of each), plus a few combined cheap points. --full adds a grid of combinations.
// Cases are those of the validation matrix (bench/fidelity/matrix.csv, --cases matrix for all);
// each sweeps round its own grid (cell sizes relative to the case's), and with several cases the
// report closes with one front over all of them (costs summed, errors averaged), which says
// whether the defaults are on it. A configuration whose grid does not fit a case is left out.
// --converged none skips the converged reference (beyond the small rooms it costs hours).
//
//   build-pareto/bench/pareto/bench_pareto                   # default sweep: 10.5 min here with
//                                                            # the converged run, 4 min cached
//   build-pareto/bench/pareto/bench_pareto --seeds 1,2,3     # means over 3 seeds (7.5 min cached)
//   build-pareto/bench/pareto/bench_pareto --full --cases closed-room,door --duration_s 90
//   build/bench/pareto/bench_pareto --cases matrix --converged none    # every matrix case
//
// Cost is CPU seconds per simulated second by default (--cost cpu) with --threads 1: on a shared
// machine wall time measures the neighbours; on an idle one the two agree. --cost wall plots
// wall seconds instead; the CSV holds both.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "bench/fidelity/fds_reference.h"
#include "bench/fidelity/fidelity_case.h"
#include "bench/fidelity/validation_matrix.h"
#include "bench/pareto/pareto_sweep.h"
#include "image/png_encoder.h"
#include "image/rgb_image.h"
#include "server/report/line_chart.h"
#include "server/scenario/scenario_loader.h"
#include "server/tools/sim_runner.h"

ABSL_FLAG(std::string, cases, "closed-room",
          "Comma-separated cases of --matrix, or \"matrix\" for all of them.");
ABSL_FLAG(std::string, matrix, SMOKE_FIDELITY_MATRIX,
          "The validation matrix (bench/fidelity/matrix.csv): each case's FDS folder and scenario.");
ABSL_FLAG(std::string, reference_dir, SMOKE_FDS_REFERENCE_DIR,
          "Folder of the shared FDS reference cases (the matrix's shared/...).");
ABSL_FLAG(std::string, repo_dir, SMOKE_REPO_DIR,
          "The repository root (the matrix's other paths are relative to it).");
ABSL_FLAG(double, duration_s, 60.0, "Simulated seconds per run.");
ABSL_FLAG(std::string, backends, "cpu",
          "Comma-separated backends to sweep: cpu, reference, gpu, auto (reference is slow: "
          "6-18x the cpu backend).");
ABSL_FLAG(int32_t, threads, 1, "Worker threads for the cpu backend; 0 = all cores.");
ABSL_FLAG(bool, full, false,
          "Also sweep a grid of combinations (h 0.25..0.1 x dt 0.2..0.05 x rho0 2..8 x levels "
          "1, 3: 72 runs); hours on 2 cores.");
ABSL_FLAG(std::string, seeds, "1",
          "Comma-separated emission seeds; each configuration runs once per seed and its errors "
          "are the means (the table adds their spread when there are several).");
ABSL_FLAG(bool, default_only, false,
          "Run only the default configuration (with --seeds: the seed-to-seed spread of its "
          "error, the noise floor of the front).");
ABSL_FLAG(std::string, cost, "cpu",
          "The cost axis: cpu (process CPU seconds per simulated second) or wall.");
ABSL_FLAG(std::string, converged, "0.0833333333333333,0.025,16,3",
          "The converged reference of our own model: cell_size_m,dt_s,rho0,sample_levels (cpu "
          "backend).");
ABSL_FLAG(bool, recompute_converged, false,
          "Run the converged reference even when its cache file exists (after model changes).");
ABSL_FLAG(std::string, out_dir, "out/pareto", "Folder for the converged reference's cache.");
ABSL_FLAG(std::string, csv, "out/pareto/pareto.csv", "CSV file of every run (empty: none).");
ABSL_FLAG(std::string, png, "out/pareto/pareto.png",
          "PNG: per case, error vs FDS and error vs converged against cost (empty: none).");

namespace {

using smoke::bench::CostError;
using smoke::bench::ErrorParts;
using smoke::bench::FdsReference;
using smoke::bench::FidelityResult;
using smoke::bench::RunCurves;
using smoke::bench::SweepConfig;

struct Row {
  std::string case_name;
  SweepConfig config;
  bool is_default = false;
  bool is_converged = false;  // the converged reference itself (not on the converged front)
  double simulated_s = 0.0;
  double wall_s = 0.0;
  double cpu_s = 0.0;
  ErrorParts vs_fds;
  ErrorParts vs_converged;
  double end_soot_error = 0.0;  // vs FDS, the fidelity target's measure
  // Lowest and highest combined error over the seeds (errors above are the means over seeds;
  // simulated_s, wall_s and cpu_s the sums).
  double fds_range[2] = {0.0, 0.0};
  double conv_range[2] = {0.0, 0.0};
  int seeds = 1;
  bool front_fds = false;
  bool front_converged = false;
  int64_t particles = 0;  // alive at the end
};

double Cost(const Row& r, bool wall) { return (wall ? r.wall_s : r.cpu_s) / r.simulated_s; }

// The sweep round the defaults on a case whose grid is `cell_m` (the absolute cell sizes below
// are for the 0.25 m reference rooms and scale with it).
std::vector<SweepConfig> SweepConfigs(bool full, double cell_m) {
  SweepConfig d = smoke::bench::DefaultSweepConfig();
  const double scale = cell_m / d.cell_size_m;
  d.cell_size_m = cell_m;
  std::vector<SweepConfig> out = {d};
  auto with = [&](auto set) {
    SweepConfig c = d;
    set(c);
    out.push_back(c);
  };
  // One factor at a time, cheaper than the default. Not coarser cells: the reference room's
  // 0.25 m leak then covers no cell centre of its wall (1/3 m and 1/2 m cells), which the
  // scenario validator rejects.
  with([&](SweepConfig& c) { c.dt_s = 2.0 * d.dt_s; });
  with([&](SweepConfig& c) { c.rho0 = 0.5 * d.rho0; });
  if (d.sample_levels > 1) with([&](SweepConfig& c) { c.sample_levels = d.sample_levels - 1; });
  // One factor at a time, finer (they cannot dominate the default by cost, but show the front's
  // slope: a finer setting the default beats on error too means the default is not a
  // compromise).
  for (double f : {0.8, 0.5}) {
    with([&](SweepConfig& c) { c.cell_size_m = d.cell_size_m * f; });
  }
  for (double f : {0.5, 0.25}) with([&](SweepConfig& c) { c.dt_s = d.dt_s * f; });
  for (double f : {2.0, 4.0}) with([&](SweepConfig& c) { c.rho0 = d.rho0 * f; });
  if (d.sample_levels < 3) with([&](SweepConfig& c) { c.sample_levels = d.sample_levels + 1; });
  // A few combined points round it.
  auto add = [&](double h, double dt, double rho, int levels) {
    SweepConfig c = d;
    c.cell_size_m = h * scale;
    c.dt_s = dt;
    c.rho0 = rho;
    c.sample_levels = levels;
    for (const SweepConfig& o : out) {
      if (o.SameModel(c)) return;
    }
    out.push_back(c);
  };
  add(0.125, 0.05, 8, 3);  // the defaults before the calibration of this sweep
  add(0.2, 0.1, 4, 2);
  add(0.25, 0.05, 8, 3);
  add(0.25, 0.2, 2, 1);
  if (full) {
    for (double h : {0.25, 0.2, 0.125, 0.1}) {
      for (double dt : {0.2, 0.1, 0.05}) {
        for (double rho : {2.0, 4.0, 8.0}) {
          for (int levels : {1, 3}) add(h, dt, rho, levels);
        }
      }
    }
  }
  return out;
}

absl::StatusOr<SweepConfig> ParseConverged(const std::string& text) {
  const std::vector<std::string> parts = absl::StrSplit(text, ',');
  SweepConfig c;
  if (parts.size() != 4 || !absl::SimpleAtod(parts[0], &c.cell_size_m) ||
      !absl::SimpleAtod(parts[1], &c.dt_s) || !absl::SimpleAtod(parts[2], &c.rho0) ||
      !absl::SimpleAtoi(parts[3], &c.sample_levels)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--converged: want cell_size_m,dt_s,rho0,sample_levels, got \"", text, "\""));
  }
  return c;
}

struct Timed {
  FidelityResult result;
  double wall_s = 0.0;
  double cpu_s = 0.0;
};

absl::StatusOr<Timed> RunTimed(const smoke::v1::Scenario& scenario, const FdsReference& fds,
                               const smoke::bench::FidelityOptions& options) {
  const std::clock_t cpu0 = std::clock();
  const auto wall0 = std::chrono::steady_clock::now();
  absl::StatusOr<FidelityResult> r = smoke::bench::RunFidelityCase(scenario, fds, options);
  if (!r.ok()) return r.status();
  Timed t;
  t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  t.cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  t.result = *std::move(r);
  return t;
}

void MarkFronts(std::vector<Row>& rows, bool wall) {
  std::vector<CostError> fds, conv;
  for (const Row& r : rows) {
    fds.push_back({Cost(r, wall), r.vs_fds.Combined()});
    // The converged reference has error 0 against itself by construction: keep it off.
    conv.push_back({Cost(r, wall), r.is_converged ? HUGE_VAL : r.vs_converged.Combined()});
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    rows[i].front_fds = smoke::bench::Dominators(fds, static_cast<int>(i)).empty();
    rows[i].front_converged = !rows[i].is_converged && !std::isnan(conv[i].error) &&
                              smoke::bench::Dominators(conv, static_cast<int>(i)).empty();
  }
}

// Where the default sits on one front, in words.
std::string DefaultVerdict(const std::vector<Row>& rows, bool wall, bool vs_fds) {
  auto error = [vs_fds](const Row& r) {
    return vs_fds ? r.vs_fds.Combined() : r.vs_converged.Combined();
  };
  std::vector<CostError> points;
  int def = -1;
  for (size_t i = 0; i < rows.size(); ++i) {
    const bool skip = !vs_fds && rows[i].is_converged;
    points.push_back({Cost(rows[i], wall), skip ? HUGE_VAL : error(rows[i])});
    if (rows[i].is_default && rows[i].config.backend == smoke::v1::BACKEND_CPU) {
      def = static_cast<int>(i);
    }
  }
  if (def < 0) return "no default run";
  const std::vector<int> by = smoke::bench::Dominators(points, def);
  const Row& d = rows[static_cast<size_t>(def)];
  if (by.empty()) {
    return absl::StrFormat("ON the front (cost %.3g, error %.3f)", Cost(d, wall), error(d));
  }
  std::string s = absl::StrFormat("DOMINATED (cost %.3g, error %.3f) by %d run(s):",
                                  Cost(d, wall), error(d), by.size());
  for (int j : by) {
    const Row& o = rows[static_cast<size_t>(j)];
    absl::StrAppendFormat(&s, "\n      %-41s %.2fx cheaper, error %.3f (%.3f lower)",
                          o.config.Label() + (o.is_converged ? " [conv]" : ""),
                          Cost(d, wall) / Cost(o, wall), error(o), error(d) - error(o));
  }
  return s;
}

void PrintTable(const std::string& case_name, const std::vector<Row>& rows, bool wall,
                double duration_s) {
  std::cout << absl::StreamFormat(
      "\n== %s, %.0f s simulated; cost = %s s per simulated s; errors: mean of layer, soot, "
      "vis10 fractions\n",
      case_name, duration_s, wall ? "wall" : "CPU");
  std::cout << absl::StreamFormat(
      "%-41s %7s %7s %8s %9s | %6s %6s %6s %6s %6s | %6s %6s %6s %6s | %4s %4s  %s\n", "config",
      "wall_s", "cpu_s", "cost", "particles", "F:lay", "F:soot", "F:vis", "F:err", "F:end",
      "C:lay", "C:soot", "C:vis", "C:err", "fFDS", "fCnv", "err range over seeds");
  for (const Row& r : rows) {
    std::string name = r.config.Label();
    const std::string spread =
        r.seeds > 1 && !r.is_converged
            ? absl::StrFormat("  F %.3f..%.3f C %.3f..%.3f", r.fds_range[0], r.fds_range[1],
                              r.conv_range[0], r.conv_range[1])
            : std::string();
    if (r.is_default) name += " *";
    if (r.is_converged) name += " [conv]";
    const std::string conv =
        r.is_converged
            ? absl::StrFormat("%6s %6s %6s %6s", "-", "-", "-", "-")
            : absl::StrFormat("%6.3f %6.3f %6.3f %6.3f", r.vs_converged.layer, r.vs_converged.soot,
                              r.vs_converged.vis10, r.vs_converged.Combined());
    std::cout << absl::StreamFormat(
        "%-41s %7.1f %7.1f %8.4f %9d | %6.3f %6.3f %6.3f %6.3f %6.3f | %s | %4s %4s%s\n", name,
        r.wall_s, r.cpu_s, Cost(r, wall), r.particles, r.vs_fds.layer, r.vs_fds.soot,
        r.vs_fds.vis10, r.vs_fds.Combined(), r.end_soot_error, conv, r.front_fds ? "yes" : "-",
        r.is_converged ? "n/a" : (r.front_converged ? "yes" : "-"), spread);
  }
  std::cout << "  (* = the model defaults; F: against FDS, C: against the converged run; lay, "
               "soot, vis: the three fractions, err: their mean (the plotted error); F:end: the "
               "end soot error the fidelity target checks (not in err); fFDS/fCnv: on that "
               "Pareto front)\n";
  std::cout << "  default vs FDS:       " << DefaultVerdict(rows, wall, true) << "\n";
  const bool converged = std::any_of(rows.begin(), rows.end(), [](const Row& r) {
    return !r.is_converged && !std::isnan(r.vs_converged.Combined());
  });
  std::cout << "  default vs converged: "
            << (converged ? DefaultVerdict(rows, wall, false) : "no converged run (--converged none)")
            << "\n";
}

absl::Status WriteCsv(const std::vector<Row>& rows, const std::string& path) {
  std::error_code ec;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  std::ofstream out(path);
  out << "case,cell_size_m,dt_s,rho0,sample_levels,backend,simulated_s,wall_s,cpu_s,"
         "wall_per_sim_s,cpu_per_sim_s,particles,fds_layer,fds_soot,fds_vis10,fds_error,"
         "fds_end_soot,conv_layer,conv_soot,conv_vis10,conv_error,on_front_fds,on_front_conv,"
         "is_default,is_converged,seeds,fds_error_min,fds_error_max,conv_error_min,"
         "conv_error_max\n";
  for (const Row& r : rows) {
    out << absl::StrFormat(
        "%s,%g,%g,%g,%d,%s,%g,%.4f,%.4f,%.6g,%.6g,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%s,%d,%d,%d,%d,%d,"
        "%.6g,%.6g,%.6g,%.6g\n",
        r.case_name, r.config.cell_size_m, r.config.dt_s, r.config.rho0, r.config.sample_levels,
        smoke::bench::BackendName(r.config.backend), r.simulated_s, r.wall_s, r.cpu_s,
        r.wall_s / r.simulated_s, r.cpu_s / r.simulated_s, r.particles, r.vs_fds.layer,
        r.vs_fds.soot, r.vs_fds.vis10, r.vs_fds.Combined(), r.end_soot_error,
        r.is_converged ? std::string(",,,")
                       : absl::StrFormat("%.6g,%.6g,%.6g,%.6g", r.vs_converged.layer,
                                         r.vs_converged.soot, r.vs_converged.vis10,
                                         r.vs_converged.Combined()),
        r.front_fds ? 1 : 0, r.front_converged ? 1 : 0, r.is_default ? 1 : 0,
        r.is_converged ? 1 : 0, r.seeds, r.fds_range[0], r.fds_range[1],
        r.conv_range[0], r.conv_range[1]);
  }
  out.close();
  if (!out) return absl::DataLossError(absl::StrCat(path, ": cannot write"));
  return absl::OkStatus();
}

smoke::report::LineChart Chart(const std::string& case_name, const std::vector<Row>& rows,
                               bool wall, bool vs_fds) {
  using smoke::report::ChartSeries;
  smoke::report::LineChart chart;
  chart.title = absl::StrCat(case_name, ": error vs ", vs_fds ? "FDS" : "converged run",
                             " (mean of 3 fractions)");
  chart.x_label = wall ? "wall s per simulated s" : "CPU s per simulated s";
  chart.y_label = "error";
  chart.log_x = true;
  chart.y_min = 0.0;
  ChartSeries cpu{"cpu runs", smoke::report::kChartBlue, false, true, {}, true};
  ChartSeries reference{"reference backend", smoke::report::kChartPurple, false, true, {}, true};
  ChartSeries front{"Pareto front", smoke::report::kChartGreen, false, false, {}, false};
  ChartSeries conv{"converged run", smoke::report::kChartGrey, false, true, {}, true};
  ChartSeries def{"default", smoke::report::kChartRed, false, true, {}, true};
  for (const Row& r : rows) {
    if (!vs_fds && r.is_converged) continue;
    const std::pair<double, double> p{Cost(r, wall),
                                      vs_fds ? r.vs_fds.Combined() : r.vs_converged.Combined()};
    if (r.is_default) {
      def.points.push_back(p);
    } else if (r.is_converged) {
      conv.points.push_back(p);
    } else if (r.config.backend == smoke::v1::BACKEND_REFERENCE) {
      reference.points.push_back(p);
    } else {
      cpu.points.push_back(p);
    }
    if (vs_fds ? r.front_fds : r.front_converged) front.points.push_back(p);
  }
  std::sort(front.points.begin(), front.points.end());
  chart.series.push_back(front);
  for (ChartSeries* s : {&cpu, &reference, &conv, &def}) {
    if (!s->points.empty()) chart.series.push_back(*s);
  }
  return chart;
}

absl::Status WritePng(const std::vector<std::pair<std::string, std::vector<Row>>>& by_case,
                      bool wall, bool with_converged, const std::string& path) {
  std::vector<smoke::image::RgbImage> panels;
  const int columns = with_converged ? 2 : 1;
  for (const auto& [name, rows] : by_case) {
    for (const bool vs_fds : {true, false}) {
      if (!vs_fds && !with_converged) continue;
      absl::StatusOr<smoke::image::RgbImage> img =
          smoke::report::RenderLineChart(Chart(name, rows, wall, vs_fds));
      if (!img.ok()) return img.status();
      panels.push_back(*std::move(img));
    }
  }
  const int w = panels.front().width(), h = panels.front().height();
  smoke::image::RgbImage sheet(columns * w, h * static_cast<int>(by_case.size()), {255, 255, 255});
  for (size_t p = 0; p < panels.size(); ++p) {
    const int x0 = static_cast<int>(p % static_cast<size_t>(columns)) * w;
    const int y0 = static_cast<int>(p / static_cast<size_t>(columns)) * h;
    for (int y = 0; y < panels[p].height(); ++y) {
      for (int x = 0; x < panels[p].width(); ++x) sheet.Set(x0 + x, y0 + y, panels[p].At(x, y));
    }
  }
  std::error_code ec;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  return smoke::image::WritePngFile(sheet, path);
}

int Fail(const absl::Status& s, int code = 1) {
  std::cerr << "bench_pareto: " << s.message() << "\n";
  return code;
}

// What a sweep needs of the flags, parsed once.
struct SweepPlan {
  std::vector<smoke::v1::Backend> backends;
  std::optional<SweepConfig> converged;  // none: --converged none
  std::vector<uint64_t> seeds;
  smoke::bench::FidelityOptions options;
  bool full = false;
  bool default_only = false;
  bool wall = false;
};

// The case's default configuration: the model defaults on the case's own grid.
SweepConfig CaseDefault(double cell_m) {
  SweepConfig d = smoke::bench::DefaultSweepConfig();
  d.cell_size_m = cell_m;
  return d;
}

// The converged reference's curves for `c`: from the cache, or run once and cached (then also
// returned as a row in *rows).
absl::StatusOr<RunCurves> ConvergedCurves(const smoke::bench::MatrixCase& c,
                                          const smoke::v1::Scenario& base, const FdsReference& fds,
                                          const SweepPlan& plan, std::vector<Row>* rows) {
  absl::StatusOr<smoke::v1::Scenario> scenario = smoke::bench::ApplySweepConfig(base, *plan.converged);
  if (!scenario.ok()) return scenario.status();
  const std::string cache = smoke::bench::ConvergedCachePath(
      absl::GetFlag(FLAGS_out_dir), c.name, *scenario, *plan.converged, plan.options.duration_s);
  absl::StatusOr<RunCurves> converged = absl::NotFoundError("not read");
  if (!absl::GetFlag(FLAGS_recompute_converged)) converged = smoke::bench::ReadCurves(cache);
  if (converged.ok()) {
    std::cerr << "bench_pareto: " << c.name << ": converged reference from " << cache << "\n";
    return converged;
  }
  if (!absl::IsNotFound(converged.status())) {
    std::cerr << "bench_pareto: " << converged.status().message() << "; recomputing\n";
  }
  std::cerr << "bench_pareto: " << c.name << ": converged reference " << plan.converged->Label()
            << " for " << plan.options.duration_s << " s (run once, then cached)...\n";
  absl::StatusOr<Timed> t = RunTimed(*scenario, fds, plan.options);
  if (!t.ok()) return t.status();
  converged = smoke::bench::CurvesOf(t->result);
  if (absl::Status s = smoke::bench::WriteCurves(*converged, cache); !s.ok()) return s;
  Row r;
  r.case_name = c.name;
  r.config = *plan.converged;
  r.is_converged = true;
  r.simulated_s = t->result.samples.back().t_s;
  r.wall_s = t->wall_s;
  r.cpu_s = t->cpu_s;
  r.vs_fds = smoke::bench::ErrorAgainst(t->result, smoke::bench::CurvesOf(fds));
  r.end_soot_error = smoke::bench::EndSootError(t->result);
  r.particles = t->result.samples.back().particles;
  r.fds_range[0] = r.fds_range[1] = r.vs_fds.Combined();
  rows->push_back(r);
  std::cerr << absl::StreamFormat("bench_pareto: converged: %.1f s wall, %.1f s CPU -> %s\n",
                                  t->wall_s, t->cpu_s, cache);
  return converged;
}

// One configuration over the seeds: errors are the means, times the sums. Without a converged
// reference (`converged` null) the errors against it are NaN.
absl::StatusOr<Row> RunConfig(const std::string& case_name, const smoke::v1::Scenario& base,
                              const FdsReference& fds, const RunCurves* converged,
                              const SweepConfig& config, const SweepPlan& plan, double cell_m,
                              const std::string& progress) {
  absl::StatusOr<smoke::v1::Scenario> scenario = smoke::bench::ApplySweepConfig(base, config);
  if (!scenario.ok()) return scenario.status();
  const RunCurves fds_curves = smoke::bench::CurvesOf(fds);
  const double n = static_cast<double>(plan.seeds.size());
  Row r;
  r.case_name = case_name;
  r.config = config;
  r.is_default = config.SameModel(CaseDefault(cell_m));
  r.seeds = static_cast<int>(plan.seeds.size());
  r.fds_range[0] = r.conv_range[0] = HUGE_VAL;
  r.fds_range[1] = r.conv_range[1] = -HUGE_VAL;
  for (const uint64_t seed : plan.seeds) {
    scenario->mutable_settings()->set_seed(seed);
    std::cerr << absl::StreamFormat("bench_pareto: %s %s %s seed %d\n", case_name, progress,
                                    config.Label(), seed);
    absl::StatusOr<Timed> t = RunTimed(*scenario, fds, plan.options);
    if (!t.ok()) return t.status();
    const ErrorParts f = smoke::bench::ErrorAgainst(t->result, fds_curves);
    const double nan = std::nan("");
    const ErrorParts c = converged != nullptr ? smoke::bench::ErrorAgainst(t->result, *converged)
                                              : ErrorParts{nan, nan, nan};
    r.simulated_s += t->result.samples.back().t_s;
    r.wall_s += t->wall_s;
    r.cpu_s += t->cpu_s;
    for (auto [sum, add] : {std::pair{&r.vs_fds, &f}, std::pair{&r.vs_converged, &c}}) {
      sum->layer += add->layer / n;
      sum->soot += add->soot / n;
      sum->vis10 += add->vis10 / n;
    }
    r.fds_range[0] = std::min(r.fds_range[0], f.Combined());
    r.fds_range[1] = std::max(r.fds_range[1], f.Combined());
    r.conv_range[0] = std::min(r.conv_range[0], c.Combined());
    r.conv_range[1] = std::max(r.conv_range[1], c.Combined());
    r.end_soot_error += smoke::bench::EndSootError(t->result) / n;
    r.particles = t->result.samples.back().particles;
    std::cerr << absl::StreamFormat("bench_pareto:   %.1f s wall, %.1f s CPU, error fds %.3f conv %.3f\n",
                                    t->wall_s, t->cpu_s, f.Combined(), c.Combined());
  }
  return r;
}

// Every configuration of the sweep on one case. A configuration whose grid does not fit the
// case's geometry (a grid more than half a cell off the room, an opening that covers no cell
// centre) is left out with a note.
absl::StatusOr<std::vector<Row>> SweepCase(const smoke::bench::MatrixCase& c, const SweepPlan& plan) {
  absl::StatusOr<smoke::v1::Scenario> base = smoke::scenario::LoadScenarioFile(c.scenario_path);
  if (!base.ok()) return base.status();
  absl::StatusOr<FdsReference> fds =
      FdsReference::Load(c.reference_dir, smoke::bench::ScoredDevices(*base));
  if (!fds.ok()) return fds.status();
  std::vector<Row> rows;
  std::optional<RunCurves> converged;
  if (plan.converged.has_value()) {
    absl::StatusOr<RunCurves> curves = ConvergedCurves(c, *base, *fds, plan, &rows);
    if (!curves.ok()) return curves.status();
    converged = *std::move(curves);
  }
  const double cell_m = base->room().cell_size_m();
  std::vector<SweepConfig> configs = SweepConfigs(plan.full, cell_m);
  if (plan.default_only) configs.resize(1);
  const size_t total = configs.size() * plan.backends.size();
  size_t done = 0;
  for (const smoke::v1::Backend backend : plan.backends) {
    for (SweepConfig config : configs) {
      config.backend = backend;
      ++done;
      absl::StatusOr<Row> r =
          RunConfig(c.name, *base, *fds, converged.has_value() ? &*converged : nullptr, config,
                    plan, cell_m, absl::StrFormat("[%d/%d]", done, total));
      if (absl::IsInvalidArgument(r.status())) {
        std::cerr << "bench_pareto: " << c.name << ": left out: " << r.status().message() << "\n";
        continue;
      }
      if (!r.ok()) return r.status();
      rows.push_back(*std::move(r));
    }
  }
  MarkFronts(rows, plan.wall);
  return rows;
}

// The sweep over several cases as one front: per configuration (its cell size relative to each
// case's grid, dt, rho0, levels, backend) the cost summed over the cases and the FDS error
// averaged over them, for the configurations every case ran; where the defaults sit on it.
void PrintMatrixFront(const std::vector<std::pair<std::string, std::vector<Row>>>& by_case,
                      bool wall) {
  struct Total {
    std::string label;
    bool is_default = false;
    int cases = 0;
    double cost = 0.0;
    double error = 0.0;
  };
  std::map<std::string, Total> totals;
  for (const auto& [name, rows] : by_case) {
    const double cell_m = rows.empty() ? 0.0 : std::find_if(rows.begin(), rows.end(), [](const Row& r) {
                                                  return r.is_default;
                                                })->config.cell_size_m;
    for (const Row& r : rows) {
      if (r.is_converged || !(cell_m > 0.0)) continue;
      const std::string label =
          absl::StrFormat("h=%.3gx dt=%g rho0=%g L%d %s", r.config.cell_size_m / cell_m, r.config.dt_s,
                          r.config.rho0, r.config.sample_levels, smoke::bench::BackendName(r.config.backend));
      Total& t = totals[label];
      t.label = label;
      t.is_default = r.is_default && r.config.backend == smoke::v1::BACKEND_CPU;
      ++t.cases;
      t.cost += Cost(r, wall);
      t.error += r.vs_fds.Combined();
    }
  }
  std::vector<Total> full;
  for (auto& [label, t] : totals) {
    if (t.cases != static_cast<int>(by_case.size())) continue;
    t.error /= t.cases;
    full.push_back(t);
  }
  std::vector<CostError> points;
  for (const Total& t : full) points.push_back({t.cost, t.error});
  std::cout << absl::StreamFormat(
      "\n== the whole sweep as one front (%d cases): cost = %s s per simulated s summed over the "
      "cases, error = the FDS error (mean of layer, soot, vis10 fractions) averaged over them; "
      "h relative to each case's grid\n",
      by_case.size(), wall ? "wall" : "CPU");
  std::cout << absl::StreamFormat("%-40s %9s %8s %6s\n", "config", "cost", "F:err", "front");
  for (size_t i = 0; i < full.size(); ++i) {
    const bool front = smoke::bench::Dominators(points, static_cast<int>(i)).empty();
    std::cout << absl::StreamFormat("%-40s %9.4f %8.3f %6s\n", full[i].label + (full[i].is_default ? " *" : ""),
                                    full[i].cost, full[i].error, front ? "yes" : "-");
  }
  const auto def = std::find_if(full.begin(), full.end(), [](const Total& t) { return t.is_default; });
  if (def == full.end()) {
    std::cout << "  default: not run on every case\n";
    return;
  }
  const std::vector<int> by = smoke::bench::Dominators(points, static_cast<int>(def - full.begin()));
  std::cout << "  default over the whole sweep: "
            << (by.empty() ? std::string("ON the front")
                           : absl::StrFormat("DOMINATED by %d configuration(s)", by.size()))
            << "\n";
  for (int j : by) {
    const Total& o = full[static_cast<size_t>(j)];
    std::cout << absl::StreamFormat("      %-40s %.2fx cheaper, error %.3f (%.3f lower)\n", o.label,
                                    def->cost / o.cost, o.error, def->error - o.error);
  }
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Sweeps cell size, dt, rho0, sample levels and backend on the validation matrix's cases and "
      "prints cost per simulated second against error (vs FDS and vs a converged run of our "
      "model), with the Pareto fronts, per case and over all of them.\n"
      "  bench_pareto [--cases closed-room|matrix] [--duration_s 60] [--backends cpu,reference] "
      "[--full]\n"
      "               [--converged none] [--csv out/pareto/pareto.csv] [--png out/pareto/pareto.png]");
  absl::ParseCommandLine(argc, argv);
  SweepPlan plan;
  const std::string cost_flag = absl::GetFlag(FLAGS_cost);
  if (cost_flag != "cpu" && cost_flag != "wall") {
    return Fail(absl::InvalidArgumentError("--cost: cpu or wall"), 2);
  }
  plan.wall = cost_flag == "wall";
  for (absl::string_view name : absl::StrSplit(absl::GetFlag(FLAGS_backends), ',')) {
    absl::StatusOr<smoke::v1::Backend> b = smoke::tools::ParseBackend(name);
    if (!b.ok()) return Fail(b.status(), 2);
    plan.backends.push_back(*b);
  }
  if (absl::GetFlag(FLAGS_converged) != "none") {
    absl::StatusOr<SweepConfig> converged = ParseConverged(absl::GetFlag(FLAGS_converged));
    if (!converged.ok()) return Fail(converged.status(), 2);
    plan.converged = *converged;
  }
  plan.options.duration_s = absl::GetFlag(FLAGS_duration_s);
  plan.options.threads = absl::GetFlag(FLAGS_threads);
  plan.full = absl::GetFlag(FLAGS_full);
  plan.default_only = absl::GetFlag(FLAGS_default_only);
  for (absl::string_view text : absl::StrSplit(absl::GetFlag(FLAGS_seeds), ',')) {
    uint64_t seed = 0;
    if (!absl::SimpleAtoi(text, &seed)) {
      return Fail(absl::InvalidArgumentError(absl::StrCat("--seeds: not a number: ", text)), 2);
    }
    plan.seeds.push_back(seed);
  }
  absl::StatusOr<std::vector<smoke::bench::MatrixCase>> matrix = smoke::bench::ReadMatrix(
      absl::GetFlag(FLAGS_matrix), absl::GetFlag(FLAGS_reference_dir), absl::GetFlag(FLAGS_repo_dir));
  if (!matrix.ok()) return Fail(matrix.status(), 2);
  std::vector<smoke::bench::MatrixCase> cases;
  if (absl::GetFlag(FLAGS_cases) == "matrix") {
    cases = *matrix;
  } else {
    for (absl::string_view name : absl::StrSplit(absl::GetFlag(FLAGS_cases), ',')) {
      absl::StatusOr<smoke::bench::MatrixCase> c = smoke::bench::FindCase(*matrix, name);
      if (!c.ok()) return Fail(absl::NotFoundError(absl::StrCat("--cases: ", c.status().message())), 2);
      cases.push_back(*std::move(c));
    }
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::pair<std::string, std::vector<Row>>> by_case;
  std::vector<Row> all_rows;
  for (const smoke::bench::MatrixCase& c : cases) {
    absl::StatusOr<std::vector<Row>> rows = SweepCase(c, plan);
    if (!rows.ok()) return Fail(absl::Status(rows.status().code(), absl::StrCat(c.name, ": ", rows.status().message())));
    PrintTable(c.name, *rows, plan.wall, plan.options.duration_s);
    all_rows.insert(all_rows.end(), rows->begin(), rows->end());
    by_case.emplace_back(c.name, *std::move(rows));
  }
  if (by_case.size() > 1) PrintMatrixFront(by_case, plan.wall);
  std::cout << absl::StreamFormat(
      "\nsweep took %.0f s wall\n",
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  if (const std::string path = absl::GetFlag(FLAGS_csv); !path.empty()) {
    if (absl::Status s = WriteCsv(all_rows, path); !s.ok()) return Fail(s);
    std::cout << "wrote " << path << "\n";
  }
  if (const std::string path = absl::GetFlag(FLAGS_png); !path.empty()) {
    if (absl::Status s = WritePng(by_case, plan.wall, plan.converged.has_value(), path); !s.ok()) {
      return Fail(s);
    }
    std::cout << "wrote " << path << "\n";
  }
  return 0;
}
