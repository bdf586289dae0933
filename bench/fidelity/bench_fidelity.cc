// bench_fidelity: our model against the validation matrix (bench/fidelity/matrix.csv: the FDS
// reference cases, each marked train or test), the fire-physics acceptance report. For each case
// it runs the case's scenario and prints the layer height every 15 s against FDS, the RMSE over
// the run, the time visibility at 1.8 m falls below 10 m and stays there for 10 s, the soot
// density at 1.8 m at the end, the upper layer's temperature rise and the speed, each against its
// target (the speed at 0.25 m cells, where its target holds: a case at another cell size up to
// 1000 m3 gets a run of its own there, whose cell-steps and particle-steps per second the report
// and the CSV give beside it); it writes <png_dir>/<case>-layer.png, -visibility.png, -temperature.png (our curves
// over FDS's) and <case>-samples.csv (our run, one row per second), and, with --csv, one row per
// score. A summary per split closes the report. With --convergence each case also runs at twice
// and half its cell size (where the grid stays under --max_cells) and the report gives the layer
// curves' RMSE between the sizes, in % of the room height.
//
// Each case runs with --seeds seeds (the scenario's seed and the next ones): the turbulent kick
// and the births are drawn from the seed, and a single run's visibility time moves by +-1.5 s
// (+-13 %) from seed to seed, as much as the 15 % target. A score is the median over the seeds
// and passes when the median meets the target; the range is printed beside it. The table every
// 15 s and the plots are the first seed's run.
//
//   build/bench/fidelity/bench_fidelity                  # every case whose reference is here
//   build/bench/fidelity/bench_fidelity --split test --csv out/fidelity.csv
//   build/bench/fidelity/bench_fidelity --cases door --convergence --seeds 1
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "google/protobuf/text_format.h"
#include "bench/fidelity/fds_reference.h"
#include "bench/fidelity/fidelity_case.h"
#include "bench/fidelity/nfpa92_family.h"
#include "bench/fidelity/validation_matrix.h"
#include "server/report/line_chart.h"
#include "server/scenario/scenario_loader.h"
#include "server/tools/sim_runner.h"

ABSL_FLAG(std::string, matrix, SMOKE_FIDELITY_MATRIX,
          "The validation matrix: case,split,reference,scenario,duration_s per line.");
ABSL_FLAG(std::string, cases, "",
          "Comma-separated matrix cases; empty: every case whose reference and scenario exist.");
ABSL_FLAG(std::string, split, "all", "all, train or test: the matrix cases to run.");
ABSL_FLAG(std::string, reference_dir, SMOKE_FDS_REFERENCE_DIR,
          "Folder of the shared FDS reference cases (the matrix's shared/...).");
ABSL_FLAG(std::string, repo_dir, SMOKE_REPO_DIR,
          "The repository root (the matrix's other paths are relative to it).");
ABSL_FLAG(double, duration_s, 0.0, "Simulated seconds per case; 0: the matrix's (what FDS ran).");
ABSL_FLAG(double, cell_size_m, 0.0, "Overrides every case's cell size (m); 0: the scenario's.");
ABSL_FLAG(bool, convergence, false,
          "Also run each case (first seed) at twice and half its cell size and report the layer "
          "curves' RMSE between the sizes (% of H).");
ABSL_FLAG(bool, nfpa92, true,
          "Also run the NFPA 92 filling correlations' analytic family (test split; layer height "
          "only) when no --cases are named or they name nfpa92.");
ABSL_FLAG(int64_t, max_cells, 400000,
          "--convergence skips a cell size whose grid has more cells than this.");
ABSL_FLAG(std::string, backend, "cpu", "reference, cpu, gpu or auto.");
ABSL_FLAG(int32_t, threads, 0, "Worker threads for the cpu backend; 0 = all cores.");
ABSL_FLAG(int32_t, seeds, 3,
          "Runs per case, with the scenario's seed and the next ones; scores are medians.");
ABSL_FLAG(std::string, csv, "", "Also write the scores to this CSV file.");
ABSL_FLAG(std::string, png_dir, "out/fidelity", "Folder for the PNG plots.");
ABSL_FLAG(std::string, settings, "",
          "SimSettings fields in protobuf text format, merged over every case's settings, e.g. "
          "\"bias_mode: BIAS_MODE_RELATIVE heat_decay_s: 400\" (a model variant scored with the "
          "same cases; empty: the scenarios as they are).");

namespace {

using smoke::bench::FdsReference;
using smoke::bench::FidelityResult;
using smoke::bench::FidelitySample;
using smoke::bench::MatrixCase;

struct Score {
  std::string metric;
  double ours;
  double fds;
  double error;  // what the target bounds
  std::string target;
  bool pass;
  double ours_min = 0.0;  // over the seeds (NaN: never, in a time)
  double ours_max = 0.0;
};

// "Never" (NaN) sorts after every time, so a median of times stays a time when most runs cross.
double Key(double v) { return std::isnan(v) ? std::numeric_limits<double>::infinity() : v; }

// The score whose `ours` is the median over the seeds' runs (the lower middle one for an even
// count), with the range of `ours` beside it. `runs` holds each seed's scores, in the same order.
std::vector<Score> MedianScores(const std::vector<std::vector<Score>>& runs) {
  std::vector<Score> out;
  for (size_t m = 0; m < runs.front().size(); ++m) {
    std::vector<const Score*> column;
    for (const std::vector<Score>& run : runs) column.push_back(&run[m]);
    std::sort(column.begin(), column.end(),
              [](const Score* a, const Score* b) { return Key(a->ours) < Key(b->ours); });
    Score median = *column[(column.size() - 1) / 2];
    median.ours_min = column.front()->ours;
    median.ours_max = column.back()->ours;
    out.push_back(median);
  }
  return out;
}

std::string Fmt(double v, const char* fmt = "%.2f") {
  return std::isnan(v) ? std::string("never") : absl::StrFormat(fmt, v);
}

// |ours - fds| / fds for two times that may be "never" (NaN): both never is no error, one never
// a whole one.
double TimeError(double ours, double fds) {
  if (std::isnan(ours) && std::isnan(fds)) return 0.0;
  if (std::isnan(ours) || std::isnan(fds)) return 1.0;
  return std::abs(ours - fds) / fds;
}

std::vector<Score> Scores(const FidelityResult& r) {
  std::vector<Score> scores;
  const double h = r.room_height_m;
  scores.push_back({"layer height RMSE vs z_soot50 (m)", r.layer_rmse_m, 0.0,
                    r.layer_rmse_m / h, "<= 10 % of H", r.layer_rmse_m <= 0.1 * h});
  for (int i = 0; i < 2; ++i) {
    const double err = TimeError(r.ours_vis10_s[i], r.fds_vis10_s[i]);
    scores.push_back({absl::StrCat("time vis. at 1.8 m < 10 m for 10 s at loc", i + 1, " (s)"),
                      r.ours_vis10_s[i], r.fds_vis10_s[i], err, "within 15 %", err <= 0.15});
  }
  const double soot_err =
      std::abs(r.ours_end_soot_kg_m3 - r.fds_end_soot_kg_m3) / r.fds_end_soot_kg_m3;
  scores.push_back({"soot at 1.8 m at the end (kg/m3)", r.ours_end_soot_kg_m3,
                    r.fds_end_soot_kg_m3, soot_err, "within 25 %", soot_err <= 0.25});
  const double rise_err = std::abs(r.ours_rise_k - r.fds_rise_k) / r.fds_rise_k;
  scores.push_back({"upper layer rise: mean from 30 s (K)", r.ours_rise_k, r.fds_rise_k, rise_err,
                    "within 20 %", rise_err <= 0.20});
  scores.push_back({"temperature inversion in the layer (cells)",
                    static_cast<double>(r.inversion_cells), 0.0,
                    static_cast<double>(r.inversion_cells), "<= 1 cell", r.inversion_cells <= 1});
  return scores;
}

// The speed targets hold at 0.25 m cells on one core: >= 100x real time for rooms up to 100 m3,
// >= 20x for halls up to 1000 m3. A larger space is timed at its own cell size against 20x.
inline constexpr double kSpeedCellM = 0.25;
inline constexpr double kSpeedMaxVolumeM3 = 1000.0;

// How fast a case ran at the cell size its speed target names.
struct SpeedRun {
  double cell_m = 0.0;
  double speed = 0.0;  // simulated s per wall s (the median over the seeds' runs where timed so)
  double speed_min = 0.0, speed_max = 0.0;  // over those runs
  double cell_steps_per_s = 0.0;
  double particle_steps_per_s = 0.0;
};

SpeedRun SpeedOf(const FidelityResult& r, double cell_m) {
  return {cell_m, r.speed, r.speed, r.speed, r.cell_steps_per_s, r.particle_steps_per_s};
}

Score SpeedScore(const SpeedRun& run, double volume_m3) {
  const double target = volume_m3 <= 100.0 ? 100.0 : 20.0;
  return {"speed (simulated s per wall s)", run.speed, 0.0, run.speed,
          absl::StrFormat(">= %.0f at %.3g m", target, run.cell_m), run.speed >= target,
          run.speed_min, run.speed_max};
}

absl::Status WritePlots(const std::string& name, const FidelityResult& r, const FdsReference& fds,
                        const std::string& dir) {
  using smoke::report::ChartSeries;
  using smoke::report::LineChart;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return absl::ErrnoToStatus(ec.value(), absl::StrCat(dir, ": cannot create"));
  auto ours = [&](auto get) {
    std::vector<std::pair<double, double>> pts;
    for (const FidelitySample& s : r.samples) pts.push_back({s.t_s, get(s)});
    return pts;
  };
  auto theirs = [](const smoke::bench::Series& s) {
    std::vector<std::pair<double, double>> pts;
    for (size_t i = 0; i < s.t_s.size(); ++i) pts.push_back({s.t_s[i], s.value[i]});
    return pts;
  };
  LineChart layer;
  layer.title = absl::StrCat(name, ": layer height");
  layer.x_label = "time s";
  layer.y_label = "height m";
  layer.y_max = r.room_height_m;
  layer.series = {
      {"ours soot 50%", smoke::report::kChartBlue, false, false,
       ours([](const FidelitySample& s) { return s.layer_m; })},
      {"fds soot 50%", smoke::report::kChartOrange, false, false, theirs(fds.soot50_m)},
      {"ours thermal", smoke::report::kChartBlue, true, false,
       ours([](const FidelitySample& s) { return s.thermal_m; })},
      {"fds layer height", smoke::report::kChartOrange, true, false, theirs(fds.zint_locmean_m)},
  };
  if (absl::Status s = smoke::report::WriteLineChartPng(layer, dir + "/" + name + "-layer.png");
      !s.ok()) {
    return s;
  }
  LineChart vis;
  vis.title = absl::StrCat(name, ": visibility at 1.8 m");
  vis.x_label = "time s";
  vis.y_label = "visibility m";
  vis.y_max = 30.0;
  vis.series = {
      {"ours loc1", smoke::report::kChartBlue, false, false,
       ours([](const FidelitySample& s) { return s.visibility_m[0]; })},
      {"ours loc2", smoke::report::kChartBlue, true, false,
       ours([](const FidelitySample& s) { return s.visibility_m[1]; })},
      {"fds loc1", smoke::report::kChartOrange, false, false, theirs(fds.visibility_m[0])},
      {"fds loc2", smoke::report::kChartOrange, true, false, theirs(fds.visibility_m[1])},
  };
  if (absl::Status s = smoke::report::WriteLineChartPng(vis, dir + "/" + name + "-visibility.png");
      !s.ok()) {
    return s;
  }
  LineChart temp;
  temp.title = absl::StrCat(name, ": upper layer temperature");
  temp.x_label = "time s";
  temp.y_label = "temperature C";
  temp.series = {
      {"ours", smoke::report::kChartBlue, false, false,
       ours([](const FidelitySample& s) { return s.upper_c; })},
      {"fds", smoke::report::kChartOrange, false, false, theirs(fds.upper_c)},
  };
  return smoke::report::WriteLineChartPng(temp, dir + "/" + name + "-temperature.png");
}


// One line of the matrix.
// The matrix cases the flags select; a named case that is not in the matrix is an error.
absl::StatusOr<std::vector<MatrixCase>> SelectCases(const std::vector<MatrixCase>& matrix) {
  const std::string split = absl::GetFlag(FLAGS_split);
  if (split != "all" && split != "train" && split != "test") {
    return absl::InvalidArgumentError(absl::StrCat("--split ", split, ": want all, train or test"));
  }
  std::vector<MatrixCase> out;
  const std::string names = absl::GetFlag(FLAGS_cases);
  if (!names.empty()) {
    for (absl::string_view name : absl::StrSplit(names, ',')) {
      if (absl::StartsWith(name, "nfpa92")) continue;  // the analytic family (RunNfpa92Case)
      absl::StatusOr<MatrixCase> c = smoke::bench::FindCase(matrix, name);
      if (!c.ok()) return absl::NotFoundError(absl::StrCat("--cases: ", c.status().message()));
      out.push_back(*std::move(c));
    }
  } else {
    out = matrix;
  }
  out.erase(std::remove_if(out.begin(), out.end(),
                           [&](const MatrixCase& c) { return split != "all" && c.split != split; }),
            out.end());
  return out;
}

// The layer curve of a run, sampled every second.
smoke::bench::Series LayerSeries(const FidelityResult& r) {
  smoke::bench::Series s;
  for (const FidelitySample& x : r.samples) {
    s.t_s.push_back(x.t_s);
    s.value.push_back(x.layer_m);
  }
  return s;
}

// RMSE between two runs' layer curves over t >= 1 s.
double CurveRmse(const FidelityResult& a, const FidelityResult& b) {
  const smoke::bench::Series sb = LayerSeries(b);
  double sq = 0.0;
  int n = 0;
  for (const FidelitySample& x : a.samples) {
    if (x.t_s < 1.0) continue;
    sq += std::pow(x.layer_m - sb.At(x.t_s), 2.0);
    ++n;
  }
  return n > 0 ? std::sqrt(sq / n) : 0.0;
}

absl::Status WriteSamplesCsv(const std::string& path, const FidelityResult& r,
                             const FdsReference& fds) {
  std::ofstream out(path);
  out << "time_s,layer_m,fds_soot50_m,thermal_m,fds_zint_m,upper_c,fds_upper_c,vis_loc1_m,"
         "fds_vis_loc1_m,vis_loc2_m,fds_vis_loc2_m,soot_head_kg_m3,fds_soot_head_kg_m3,particles\n";
  for (const FidelitySample& s : r.samples) {
    const double t = s.t_s;
    out << absl::StrFormat("%.3f,%.4f,%.4f,%.4f,%.4f,%.2f,%.2f,%.3f,%.3f,%.3f,%.3f,%.6g,%.6g,%d\n",
                           t, s.layer_m, fds.soot50_m.At(t), s.thermal_m, fds.zint_locmean_m.At(t),
                           s.upper_c, fds.upper_c.At(t), s.visibility_m[0],
                           fds.visibility_m[0].At(t), s.visibility_m[1], fds.visibility_m[1].At(t),
                           0.5 * (s.soot_head_kg_m3[0] + s.soot_head_kg_m3[1]),
                           0.5 * (fds.soot_head_kg_m3[0].At(t) + fds.soot_head_kg_m3[1].At(t)),
                           s.particles);
  }
  if (!out) return absl::UnavailableError(absl::StrCat(path, ": cannot write"));
  return absl::OkStatus();
}

void PrintTable(const FidelityResult& r, const FdsReference& fds) {
  std::cout << absl::StreamFormat("%6s %9s %9s %9s %9s %8s %8s %8s %8s %9s\n", "t_s", "layer_m",
                                  "fds_m", "thermal_m", "fds_zint", "upper_c", "fds_c", "vis1_m",
                                  "fds_vis1", "particles");
  for (const FidelitySample& s : r.samples) {
    const double t = s.t_s;
    if (std::fmod(t + 1e-6, 15.0) > 1e-3) continue;
    std::cout << absl::StreamFormat("%6.0f %9.2f %9.2f %9.2f %9.2f %8.1f %8.1f %8.2f %8.2f %9d\n",
                                    t, s.layer_m, fds.soot50_m.At(t), s.thermal_m,
                                    fds.zint_locmean_m.At(t), s.upper_c, fds.upper_c.At(t),
                                    s.visibility_m[0], fds.visibility_m[0].At(t), s.particles);
  }
}

// What one case's runs gave, for the summary.
struct CaseOutcome {
  std::string name;
  std::string split;
  std::vector<Score> scores;  // medians over the seeds
  SpeedRun speed;
  const char* skipped = nullptr;  // why it did not run
  double convergence_pct[2] = {std::nan(""), std::nan("")};  // 2h vs h, h/2 vs h
};

// Runs `scenario` at cell size `cell_m` (seed as set), for --convergence.
absl::StatusOr<FidelityResult> RunAtCellSize(smoke::v1::Scenario scenario, double cell_m,
                                             const FdsReference& fds,
                                             const smoke::bench::FidelityOptions& options) {
  scenario.mutable_room()->set_cell_size_m(cell_m);
  return smoke::bench::RunFidelityCase(scenario, fds, options);
}

// The case's speed at the cell size of its target (kSpeedCellM up to kSpeedMaxVolumeM3): the
// median of the seeds' runs when they ran at that size, else a run of its own there (the first
// seed; the scenario's seed as set). `speeds` are the seeds' runs' speeds, `first` the first's.
absl::StatusOr<SpeedRun> MeasureSpeed(const smoke::v1::Scenario& scenario,
                                      const FidelityResult& first, std::vector<double> speeds,
                                      const FdsReference& fds,
                                      const smoke::bench::FidelityOptions& options) {
  const double h = scenario.room().cell_size_m();
  if (std::abs(h - kSpeedCellM) < 1e-9 || first.room_volume_m3 > kSpeedMaxVolumeM3) {
    SpeedRun run = SpeedOf(first, h);
    std::sort(speeds.begin(), speeds.end());
    run.speed = speeds[(speeds.size() - 1) / 2];
    run.speed_min = speeds.front();
    run.speed_max = speeds.back();
    return run;
  }
  std::cerr << "bench_fidelity: " << scenario.name() << ": speed run at " << kSpeedCellM
            << " m...\n";
  absl::StatusOr<FidelityResult> r = RunAtCellSize(scenario, kSpeedCellM, fds, options);
  if (!r.ok()) {
    return absl::Status(r.status().code(), absl::StrCat("speed run at ", kSpeedCellM, " m: ",
                                                        r.status().message()));
  }
  return SpeedOf(*r, kSpeedCellM);
}

// Runs one matrix case over the seeds, prints its report and plots; the outcome for the summary.
absl::StatusOr<CaseOutcome> RunCase(const MatrixCase& c, const smoke::v1::SimSettings& overrides,
                                    smoke::v1::Backend backend, int seeds) {
  CaseOutcome outcome;
  outcome.name = c.name;
  outcome.split = c.split;
  if (!std::filesystem::exists(c.reference_dir)) {
    outcome.skipped = "no FDS reference yet";
    return outcome;
  }
  if (!std::filesystem::exists(c.scenario_path)) {
    outcome.skipped = "no scenario yet";
    return outcome;
  }
  absl::StatusOr<smoke::v1::Scenario> scenario = smoke::scenario::LoadScenarioFile(c.scenario_path);
  if (!scenario.ok()) return scenario.status();
  absl::StatusOr<FdsReference> fds =
      FdsReference::Load(c.reference_dir, smoke::bench::ScoredDevices(*scenario));
  if (!fds.ok()) return fds.status();
  scenario->mutable_settings()->MergeFrom(overrides);
  scenario->mutable_settings()->set_backend(backend);
  if (const double h = absl::GetFlag(FLAGS_cell_size_m); h > 0.0) {
    scenario->mutable_room()->set_cell_size_m(h);
  }
  smoke::bench::FidelityOptions options;
  options.duration_s = absl::GetFlag(FLAGS_duration_s) > 0.0 ? absl::GetFlag(FLAGS_duration_s)
                                                             : c.duration_s;
  options.threads = absl::GetFlag(FLAGS_threads);
  const uint64_t first_seed =
      scenario->settings().has_seed() ? scenario->settings().seed() : uint64_t{1};
  std::vector<std::vector<Score>> runs;
  std::vector<double> speeds;
  std::optional<FidelityResult> first;
  for (int k = 0; k < seeds; ++k) {
    const uint64_t seed = first_seed + static_cast<uint64_t>(k);
    scenario->mutable_settings()->set_seed(seed);
    std::cerr << "bench_fidelity: " << c.name << " (" << c.split << "): " << options.duration_s
              << " s at " << scenario->room().cell_size_m() << " m, seed " << seed << " (" << k + 1
              << " of " << seeds << ")...\n";
    absl::StatusOr<FidelityResult> r = smoke::bench::RunFidelityCase(*scenario, *fds, options);
    if (!r.ok()) return absl::Status(r.status().code(), absl::StrCat(c.name, ": ", r.status().message()));
    runs.push_back(Scores(*r));
    speeds.push_back(r->speed);
    if (k == 0) first = *std::move(r);
  }
  outcome.scores = MedianScores(runs);
  const FidelityResult& r = *first;
  scenario->mutable_settings()->set_seed(first_seed);
  absl::StatusOr<SpeedRun> speed = MeasureSpeed(*scenario, r, speeds, *fds, options);
  if (!speed.ok()) return absl::Status(speed.status().code(), absl::StrCat(c.name, ": ", speed.status().message()));
  outcome.speed = *speed;
  outcome.scores.push_back(SpeedScore(outcome.speed, r.room_volume_m3));
  std::cout << absl::StreamFormat(
      "\n== %s [%s] (backend %s, %.0f s simulated in %.2f s wall at %.3g m cells; seed %d of %d "
      "seeds; %.3g M cell-steps/s, %.3g M particle-steps/s, compression solve <= %d iterations)\n",
      c.name, c.split, r.backend, r.samples.back().t_s, r.wall_s, scenario->room().cell_size_m(),
      first_seed, seeds, r.cell_steps_per_s * 1e-6, r.particle_steps_per_s * 1e-6,
      r.compression_iterations_max);
  PrintTable(r, *fds);
  const std::string dir = absl::GetFlag(FLAGS_png_dir);
  if (absl::Status s = WritePlots(c.name, r, *fds, dir); !s.ok()) return s;
  if (absl::Status s = WriteSamplesCsv(absl::StrCat(dir, "/", c.name, "-samples.csv"), r, *fds);
      !s.ok()) {
    return s;
  }
  if (absl::GetFlag(FLAGS_convergence)) {
    scenario->mutable_settings()->set_seed(first_seed);
    const double h = scenario->room().cell_size_m();
    const double factors[2] = {2.0, 0.5};
    for (int f = 0; f < 2; ++f) {
      const double cell = h * factors[f];
      const double cells = std::ceil(scenario->room().size_m().x() / cell) *
                           std::ceil(scenario->room().size_m().y() / cell) *
                           std::ceil(scenario->room().size_m().z() / cell);
      if (cells > static_cast<double>(absl::GetFlag(FLAGS_max_cells))) continue;
      std::cerr << "bench_fidelity: " << c.name << ": convergence run at " << cell << " m...\n";
      absl::StatusOr<FidelityResult> other = RunAtCellSize(*scenario, cell, *fds, options);
      if (absl::IsInvalidArgument(other.status())) {  // the geometry does not fit that grid
        std::cout << absl::StreamFormat("  convergence: no run at %.3g m: %s\n", cell,
                                        other.status().message());
        continue;
      }
      if (!other.ok()) return other.status();
      outcome.convergence_pct[f] = 100.0 * CurveRmse(r, *other) / r.room_height_m;
      std::cout << absl::StreamFormat(
          "  convergence: layer curve at %.3g m vs %.3g m: RMSE %.3f m = %.1f %% of H (target "
          "<= 5 %%); vs FDS %.3f m; %.1f simulated s per wall s\n",
          cell, h, CurveRmse(r, *other), outcome.convergence_pct[f], other->layer_rmse_m,
          other->speed);
    }
  }
  return outcome;
}

// One case of the NFPA 92 family over the seeds: the layer height against the correlation, up
// to where it applies, and the speed.
absl::StatusOr<CaseOutcome> RunNfpa92Case(const smoke::bench::Nfpa92Case& c,
                                          const smoke::v1::SimSettings& overrides,
                                          smoke::v1::Backend backend, int seeds) {
  CaseOutcome outcome;
  outcome.name = c.name;
  outcome.split = "test";
  smoke::v1::Scenario scenario = smoke::bench::Nfpa92Scenario(c);
  scenario.mutable_settings()->MergeFrom(overrides);
  scenario.mutable_settings()->set_backend(backend);
  const FdsReference reference = smoke::bench::Nfpa92Reference(c, scenario);
  smoke::bench::FidelityOptions options;
  options.duration_s = smoke::bench::Nfpa92DurationS(c, scenario);
  options.threads = absl::GetFlag(FLAGS_threads);
  std::vector<std::vector<Score>> runs;
  std::vector<double> speeds;
  std::optional<FidelityResult> first;
  for (int k = 0; k < seeds; ++k) {
    scenario.mutable_settings()->set_seed(1 + static_cast<uint64_t>(k));
    std::cerr << "bench_fidelity: " << c.name << " (NFPA 92): " << options.duration_s << " s at "
              << scenario.room().cell_size_m() << " m, seed " << k + 1 << " of " << seeds << "...\n";
    absl::StatusOr<FidelityResult> r = smoke::bench::RunFidelityCase(scenario, reference, options);
    if (!r.ok()) return absl::Status(r.status().code(), absl::StrCat(c.name, ": ", r.status().message()));
    runs.push_back({Scores(*r).front()});  // the layer height only
    speeds.push_back(r->speed);
    if (k == 0) {
      std::cout << absl::StreamFormat(
          "\n== %s [test, NFPA 92: H %.3g m, A/H^2 %.3g, %s] (%.0f s at %.3g m cells, %.2f s "
          "wall)\n",
          c.name, c.height_m, c.aspect,
          c.alpha_kw_per_s2 > 0.0 ? absl::StrFormat("alpha %.4g kW/s2", c.alpha_kw_per_s2)
                                  : absl::StrFormat("%.0f kW", c.hrr_kw),
          options.duration_s, scenario.room().cell_size_m(), r->wall_s);
      PrintTable(*r, reference);
      first = *std::move(r);
    }
  }
  outcome.scores = MedianScores(runs);
  scenario.mutable_settings()->set_seed(1);
  absl::StatusOr<SpeedRun> speed = MeasureSpeed(scenario, *first, speeds, reference, options);
  if (!speed.ok()) return absl::Status(speed.status().code(), absl::StrCat(c.name, ": ", speed.status().message()));
  outcome.speed = *speed;
  outcome.scores.push_back(SpeedScore(outcome.speed, first->room_volume_m3));
  return outcome;
}

void PrintScores(const CaseOutcome& outcome, int seeds, std::vector<std::string>* csv_rows) {
  std::cout << absl::StreamFormat("  %-46s %-15s %-23s  %-14s %-13s\n", "score",
                                  seeds > 1 ? "ours (median)" : "ours", "range over seeds", "fds",
                                  "target");
  for (const Score& score : outcome.scores) {
    const std::string range =
        seeds > 1 ? absl::StrCat(Fmt(score.ours_min, "%.4g"), " .. ", Fmt(score.ours_max, "%.4g"))
                  : std::string("-");
    std::cout << absl::StreamFormat("  %-46s %-15s %-23s  %-14s %-13s %s\n", score.metric,
                                    Fmt(score.ours, "%.4g"), range,
                                    score.fds == 0.0 ? std::string("-") : Fmt(score.fds, "%.4g"),
                                    score.target, score.pass ? "PASS" : "FAIL");
    csv_rows->push_back(absl::StrFormat("%s,%s,%s,%.6g,%.6g,%.6g,%s,%d,%.6g,%.6g,%d", outcome.name,
                                        outcome.split, score.metric, score.ours, score.fds,
                                        score.error, score.target, score.pass ? 1 : 0,
                                        score.ours_min, score.ours_max, seeds));
  }
  // The throughput of the speed run: reported, no target (not a score).
  const SpeedRun& run = outcome.speed;
  std::cout << absl::StreamFormat("  %-46s %.3g M cell-steps/s, %.3g M particle-steps/s at %.3g m\n",
                                  "throughput of the speed run", run.cell_steps_per_s * 1e-6,
                                  run.particle_steps_per_s * 1e-6, run.cell_m);
  const std::pair<const char*, double> rates[2] = {
      {"throughput: M cell-steps per wall s", run.cell_steps_per_s * 1e-6},
      {"throughput: M particle-steps per wall s", run.particle_steps_per_s * 1e-6}};
  for (const auto& [metric, value] : rates) {
    csv_rows->push_back(absl::StrFormat("%s,%s,%s,%.6g,0,%.6g,at %.3g m,1,%.6g,%.6g,%d", outcome.name,
                                        outcome.split, metric, value, value, run.cell_m, value,
                                        value, seeds));
  }
}

// One line per case, then the pass counts per split and metric.
void PrintSummary(const std::vector<CaseOutcome>& outcomes) {
  std::cout << "\n== summary (medians over the seeds; error as the target states it)\n";
  std::cout << absl::StreamFormat("  %-22s %-5s %9s %9s %9s %9s %9s %9s %9s %8s %8s\n", "case",
                                  "split", "layer%H", "vis1_err", "vis2_err", "soot_err",
                                  "rise_err", "invert", "speed", "conv2h%", "convh/2%");
  for (const CaseOutcome& o : outcomes) {
    if (o.skipped != nullptr) {
      std::cout << absl::StreamFormat("  %-22s %-5s skipped: %s\n", o.name, o.split, o.skipped);
      continue;
    }
    std::cout << absl::StreamFormat("  %-22s %-5s", o.name, o.split);
    for (const char* prefix : {"layer height", "time vis. at 1.8 m < 10 m for 10 s at loc1",
                               "time vis. at 1.8 m < 10 m for 10 s at loc2", "soot at 1.8 m",
                               "upper layer rise", "temperature inversion", "speed"}) {
      const auto s = std::find_if(o.scores.begin(), o.scores.end(), [&](const Score& x) {
        return absl::StartsWith(x.metric, prefix);
      });
      if (s == o.scores.end()) {
        std::cout << absl::StreamFormat(" %8s ", "-");
        continue;
      }
      const bool speed = absl::StartsWith(s->metric, "speed") ||
                         absl::StartsWith(s->metric, "temperature inversion");
      std::cout << absl::StreamFormat(" %8s%s", Fmt(speed ? s->error : 100.0 * s->error, "%.1f"),
                                      s->pass ? " " : "*");
    }
    const auto conv = [](double pct) {
      return std::isnan(pct) ? std::string("-") : absl::StrFormat("%.1f", pct);
    };
    std::cout << absl::StreamFormat(" %8s %8s\n", conv(o.convergence_pct[0]),
                                    conv(o.convergence_pct[1]));
  }
  std::cout << "  (* = fails its target; errors in %, inversion in cells, speed in simulated s "
               "per wall s)\n";
  for (const char* split : {"train", "test"}) {
    int cases = 0, passed = 0, total = 0;
    for (const CaseOutcome& o : outcomes) {
      if (o.split != split || o.skipped != nullptr) continue;
      ++cases;
      for (const Score& s : o.scores) {
        ++total;
        passed += s.pass ? 1 : 0;
      }
    }
    std::cout << absl::StreamFormat("  %s: %d cases, %d of %d scores pass\n", split, cases, passed,
                                    total);
  }
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Runs the validation matrix (FDS reference cases) with our model and scores it.\n"
      "  bench_fidelity [--cases a,b] [--split all|train|test] [--seeds 3] [--convergence]\n"
      "                 [--cell_size_m H] [--settings TEXT] [--csv FILE] [--png_dir out/fidelity]");
  absl::ParseCommandLine(argc, argv);
  const int seeds = absl::GetFlag(FLAGS_seeds);
  if (seeds < 1 || seeds > 100) {
    std::cerr << "bench_fidelity: --seeds " << seeds << " is not in [1, 100]\n";
    return 2;
  }
  absl::StatusOr<smoke::v1::Backend> backend =
      smoke::tools::ParseBackend(absl::GetFlag(FLAGS_backend));
  if (!backend.ok()) {
    std::cerr << "bench_fidelity: " << backend.status().message() << "\n";
    return 2;
  }
  smoke::v1::SimSettings overrides;
  if (!google::protobuf::TextFormat::ParseFromString(absl::GetFlag(FLAGS_settings), &overrides)) {
    std::cerr << "bench_fidelity: --settings: not SimSettings in text format (the parser's message "
                 "is above)\n";
    return 2;
  }
  absl::StatusOr<std::vector<MatrixCase>> matrix = smoke::bench::ReadMatrix(
      absl::GetFlag(FLAGS_matrix), absl::GetFlag(FLAGS_reference_dir), absl::GetFlag(FLAGS_repo_dir));
  if (!matrix.ok()) {
    std::cerr << "bench_fidelity: " << matrix.status().message() << "\n";
    return 2;
  }
  absl::StatusOr<std::vector<MatrixCase>> cases = SelectCases(*matrix);
  if (!cases.ok()) {
    std::cerr << "bench_fidelity: " << cases.status().message() << "\n";
    return 2;
  }
  std::vector<std::string> csv_rows;
  std::vector<CaseOutcome> outcomes;
  for (const MatrixCase& c : *cases) {
    absl::StatusOr<CaseOutcome> outcome = RunCase(c, overrides, *backend, seeds);
    if (!outcome.ok()) {
      std::cerr << "bench_fidelity: " << outcome.status().message() << "\n";
      return 1;
    }
    if (outcome->skipped == nullptr) PrintScores(*outcome, seeds, &csv_rows);
    outcomes.push_back(*std::move(outcome));
  }
  const std::string names = absl::GetFlag(FLAGS_cases);
  if (absl::GetFlag(FLAGS_nfpa92) && absl::GetFlag(FLAGS_split) != "train" &&
      (names.empty() || absl::StrContains(names, "nfpa92"))) {
    for (const smoke::bench::Nfpa92Case& c : smoke::bench::Nfpa92Family()) {
      absl::StatusOr<CaseOutcome> outcome = RunNfpa92Case(c, overrides, *backend, seeds);
      if (!outcome.ok()) {
        std::cerr << "bench_fidelity: " << outcome.status().message() << "\n";
        return 1;
      }
      PrintScores(*outcome, seeds, &csv_rows);
      outcomes.push_back(*std::move(outcome));
    }
  }
  PrintSummary(outcomes);
  if (const std::string path = absl::GetFlag(FLAGS_csv); !path.empty()) {
    std::ofstream out(path);
    out << "case,split,metric,ours,fds,error,target,pass,ours_min,ours_max,seeds\n";
    for (const std::string& row : csv_rows) out << row << "\n";
    if (!out) {
      std::cerr << "bench_fidelity: cannot write " << path << "\n";
      return 1;
    }
  }
  return 0;
}
