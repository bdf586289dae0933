// bench_fidelity: our model against the FDS reference cases (shared/reference/fds), the fire-
// physics acceptance report. For each case it runs scenarios/fds-<case>.textproto and prints the
// layer height every 15 s against FDS, the RMSE over the run, the time visibility at 1.8 m falls
// below 10 m, the soot density at 1.8 m at the end and the wall time, each against its target;
// it writes <png_dir>/<case>-layer.png, -visibility.png and -temperature.png (our curves over
// FDS's) and, with --csv, one row per score.
//
// Each case runs with --seeds seeds (the scenario's seed and the next ones): the turbulent kick
// and the births are drawn from the seed, and a single run's visibility time moves by +-1.5 s
// (+-13 %) from seed to seed, as much as the 15 % target. A score is the median over the seeds
// and passes when the median meets the target; the range is printed beside it. The table every
// 15 s and the plots are the first seed's run.
//
//   build/bench/fidelity/bench_fidelity                    # both cases, 180 s, cpu backend
//   build/bench/fidelity/bench_fidelity --cases door --csv out/fidelity.csv
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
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
#include "absl/strings/str_split.h"
#include "google/protobuf/text_format.h"
#include "bench/fidelity/fds_reference.h"
#include "bench/fidelity/fidelity_case.h"
#include "server/report/line_chart.h"
#include "server/scenario/scenario_loader.h"
#include "server/tools/sim_runner.h"

ABSL_FLAG(std::string, cases, "closed-room,door",
          "Comma-separated FDS cases (folder names under --reference_dir).");
ABSL_FLAG(std::string, reference_dir, SMOKE_FDS_REFERENCE_DIR,
          "Folder of the FDS reference cases.");
ABSL_FLAG(std::string, scenario_dir, SMOKE_SCENARIO_DIR,
          "Folder holding fds-<case>.textproto.");
ABSL_FLAG(double, duration_s, 180.0, "Simulated seconds per case (FDS ran 180 s).");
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

std::vector<Score> Scores(const FidelityResult& r) {
  std::vector<Score> scores;
  const double h = r.room_height_m;
  scores.push_back({"layer height RMSE vs z_soot50 (m)", r.layer_rmse_m, 0.0,
                    r.layer_rmse_m / h, "<= 10 % of H", r.layer_rmse_m <= 0.1 * h});
  for (int i = 0; i < 2; ++i) {
    const double ours = r.ours_vis10_s[i];
    const double fds = r.fds_vis10_s[i];
    const double err = std::abs(ours - fds) / fds;
    scores.push_back({absl::StrCat("time visibility at 1.8 m < 10 m at loc", i + 1, " (s)"), ours,
                      fds, err, "within 15 %", !std::isnan(ours) && err <= 0.15});
  }
  const double soot_err =
      std::abs(r.ours_end_soot_kg_m3 - r.fds_end_soot_kg_m3) / r.fds_end_soot_kg_m3;
  scores.push_back({"soot at 1.8 m at the end (kg/m3)", r.ours_end_soot_kg_m3,
                    r.fds_end_soot_kg_m3, soot_err, "within 25 %", soot_err <= 0.25});
  scores.push_back({"speed (simulated s per wall s)", r.speed, 0.0, r.speed, ">= 100",
                    r.speed >= 100.0});
  return scores;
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

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Runs the FDS reference cases with our model and scores them against FDS.\n"
      "  bench_fidelity [--cases closed-room,door] [--duration_s 180] [--backend cpu]\n"
      "                 [--seeds 3] [--csv FILE] [--png_dir out/fidelity]");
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
  std::vector<std::string> csv_rows;
  bool all_pass = true;
  const std::vector<std::string> cases = absl::StrSplit(absl::GetFlag(FLAGS_cases), ',');
  for (const std::string& name : cases) {
    absl::StatusOr<FdsReference> fds =
        FdsReference::Load(absl::StrCat(absl::GetFlag(FLAGS_reference_dir), "/", name));
    if (!fds.ok()) {
      std::cerr << "bench_fidelity: " << fds.status().message() << "\n";
      return 2;
    }
    const std::string scenario_path =
        absl::StrCat(absl::GetFlag(FLAGS_scenario_dir), "/fds-", name, ".textproto");
    absl::StatusOr<smoke::v1::Scenario> scenario =
        smoke::scenario::LoadScenarioFile(scenario_path);
    if (!scenario.ok()) {
      std::cerr << "bench_fidelity: " << scenario.status().message() << "\n";
      return 2;
    }
    scenario->mutable_settings()->MergeFrom(overrides);
    scenario->mutable_settings()->set_backend(*backend);
    smoke::bench::FidelityOptions options;
    options.duration_s = absl::GetFlag(FLAGS_duration_s);
    options.threads = absl::GetFlag(FLAGS_threads);
    const uint64_t first_seed =
        scenario->settings().has_seed() ? scenario->settings().seed() : uint64_t{1};
    std::vector<std::vector<Score>> runs;
    absl::StatusOr<FidelityResult> first;
    for (int k = 0; k < seeds; ++k) {
      const uint64_t seed = first_seed + static_cast<uint64_t>(k);
      scenario->mutable_settings()->set_seed(seed);
      std::cerr << "bench_fidelity: running " << scenario_path << " for " << options.duration_s
                << " s, seed " << seed << " (" << k + 1 << " of " << seeds << ")...\n";
      absl::StatusOr<FidelityResult> r = smoke::bench::RunFidelityCase(*scenario, *fds, options);
      if (!r.ok()) {
        std::cerr << "bench_fidelity: " << scenario_path << ": " << r.status().message() << "\n";
        return 1;
      }
      runs.push_back(Scores(*r));
      if (k == 0) first = std::move(r);
    }
    const FidelityResult* r = &*first;
    std::cout << absl::StreamFormat(
        "\n== %s (backend %s, %.0f s simulated in %.2f s wall; seed %d of %d seeds)\n", name,
        r->backend, r->samples.back().t_s, r->wall_s, first_seed, seeds);
    std::cout << absl::StreamFormat("%6s %9s %9s %9s %9s %8s %8s %8s %8s %9s\n", "t_s",
                                    "layer_m", "fds_m", "thermal_m", "fds_zint", "upper_c",
                                    "fds_c", "vis1_m", "fds_vis1", "particles");
    for (const FidelitySample& s : r->samples) {
      const double t = s.t_s;
      if (std::fmod(t + 1e-6, 15.0) > 1e-3) continue;
      std::cout << absl::StreamFormat("%6.0f %9.2f %9.2f %9.2f %9.2f %8.1f %8.1f %8.2f %8.2f %9d\n",
                                      t, s.layer_m, fds->soot50_m.At(t), s.thermal_m,
                                      fds->zint_locmean_m.At(t), s.upper_c, fds->upper_c.At(t),
                                      s.visibility_m[0], fds->visibility_m[0].At(t), s.particles);
    }
    std::cout << absl::StreamFormat("  %-46s %-15s %-23s  %-14s %-13s\n", "score",
                                    seeds > 1 ? "ours (median)" : "ours", "range over seeds",
                                    "fds", "target");
    for (const Score& score : MedianScores(runs)) {
      const std::string range =
          seeds > 1 ? absl::StrCat(Fmt(score.ours_min, "%.4g"), " .. ", Fmt(score.ours_max, "%.4g"))
                    : std::string("-");
      std::cout << absl::StreamFormat("  %-46s %-15s %-23s  %-14s %-13s %s\n", score.metric,
                                      Fmt(score.ours, "%.4g"), range,
                                      score.fds == 0.0 ? std::string("-") : Fmt(score.fds, "%.4g"),
                                      score.target, score.pass ? "PASS" : "FAIL");
      all_pass = all_pass && score.pass;
      csv_rows.push_back(absl::StrFormat("%s,%s,%.6g,%.6g,%.6g,%s,%d,%.6g,%.6g,%d", name,
                                         score.metric, score.ours, score.fds, score.error,
                                         score.target, score.pass ? 1 : 0, score.ours_min,
                                         score.ours_max, seeds));
    }
    if (absl::Status s = WritePlots(name, *r, *fds, absl::GetFlag(FLAGS_png_dir)); !s.ok()) {
      std::cerr << "bench_fidelity: " << s.message() << "\n";
      return 1;
    }
  }
  if (const std::string path = absl::GetFlag(FLAGS_csv); !path.empty()) {
    std::ofstream out(path);
    out << "case,metric,ours,fds,error,target,pass,ours_min,ours_max,seeds\n";
    for (const std::string& row : csv_rows) out << row << "\n";
    if (!out) {
      std::cerr << "bench_fidelity: cannot write " << path << "\n";
      return 1;
    }
  }
  std::cout << (all_pass ? "\nall targets met\n" : "\nsome targets not met (FAIL above)\n");
  return 0;
}
