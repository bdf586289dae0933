#include "server/tools/sim_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <system_error>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/backends/backend_factory.h"
#include "server/scenario/scenario_loader.h"
#include "server/sim/vertical_profile.h"

namespace smoke::tools {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Simulated seconds per wall second, or 0 before any wall time has passed.
double Speed(double sim_s, double wall_s) { return wall_s > 0.0 ? sim_s / wall_s : 0.0; }

absl::Status CheckPositive(const char* flag, double value) {
  if (std::isfinite(value) && value > 0.0) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("--", flag, " must be a finite number > 0, got ", value));
}

}  // namespace

absl::StatusOr<smoke::v1::Backend> ParseBackend(absl::string_view name) {
  if (name == "reference") return smoke::v1::BACKEND_REFERENCE;
  if (name == "cpu") return smoke::v1::BACKEND_CPU;
  if (name == "gpu") return smoke::v1::BACKEND_GPU;
  if (name == "auto") return smoke::v1::BACKEND_AUTO;
  return absl::InvalidArgumentError(
      absl::StrCat("--backend must be reference, cpu, gpu or auto, got \"", name, "\""));
}

absl::StatusOr<SimRunner> SimRunner::Create(const SimRunOptions& options) {
  if (options.scenario_path.empty()) return absl::InvalidArgumentError("--scenario is required");
  if (options.out_dir.empty()) return absl::InvalidArgumentError("--out is required");
  if (absl::Status s = CheckPositive("duration_s", options.duration_s); !s.ok()) return s;
  if (absl::Status s = CheckPositive("sample_every_s", options.sample_every_s); !s.ok()) return s;
  if (options.threads < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--threads must be >= 0 (0 = all cores), got ", options.threads));
  }

  absl::StatusOr<smoke::v1::Scenario> scenario =
      smoke::scenario::LoadScenarioFile(options.scenario_path);
  if (!scenario.ok()) return scenario.status();
  if (options.backend.has_value()) scenario->mutable_settings()->set_backend(*options.backend);
  sim::SolverOptions solver_options(options.threads);
  solver_options.factory = backends::AnySolverFactory();  // auto, gpu, cpu, reference
  absl::StatusOr<std::unique_ptr<sim::Simulation>> sim =
      sim::Simulation::Create(*scenario, solver_options);
  if (!sim.ok()) {
    return absl::Status(sim.status().code(),
                        absl::StrCat(options.scenario_path, ": ", sim.status().message()));
  }

  std::error_code error;
  std::filesystem::create_directories(options.out_dir, error);
  if (error) {
    return absl::ErrnoToStatus(error.value(),
                               absl::StrCat(options.out_dir, ": cannot create the directory"));
  }
  const std::filesystem::path out(options.out_dir);
  absl::StatusOr<report::CsvWriter> layer_csv = report::CsvWriter::Open(
      (out / "layer.csv").string(), {"time_s", "particles", "exited", "layer_height_m"});
  if (!layer_csv.ok()) return layer_csv.status();
  absl::StatusOr<report::CsvWriter> profile_csv = report::CsvWriter::Open(
      (out / "profile.csv").string(), {"time_s", "y_m", "particles_per_cell"});
  if (!profile_csv.ok()) return profile_csv.status();

  SimRunner runner(options, *std::move(sim), *std::move(layer_csv), *std::move(profile_csv));
  runner.series_.cell_size_m = runner.sim_->cells().cell_size_m();
  return runner;
}

std::vector<uint64_t> SimRunner::SampleSteps() const {
  const double dt_s = sim_->params().dt_s;
  // The tolerance keeps 60 s / 0.05 s from becoming 1201 steps through rounding.
  const auto last = static_cast<uint64_t>(std::ceil(options_.duration_s / dt_s - 1e-9));
  std::vector<uint64_t> steps;
  for (uint64_t k = 0;; ++k) {
    const auto step = static_cast<uint64_t>(
        std::llround(static_cast<double>(k) * options_.sample_every_s / dt_s));
    if (step >= last) break;
    if (steps.empty() || step > steps.back()) steps.push_back(step);
  }
  steps.push_back(last);
  return steps;
}

absl::Status SimRunner::TakeSample() {
  std::vector<uint32_t> counts;
  if (absl::Status s = sim_->solver().ReadDensity(&counts); !s.ok()) return s;
  const sim::CellMap& cells = sim_->cells();
  std::vector<double> profile = sim::VerticalProfile(cells, counts);
  const double cell_m = cells.cell_size_m();
  const double layer_m =
      sim::LayerHeight(profile, cell_m,
                       sim::kLayerThresholdOfTarget * sim_->params().target_particles_per_cell);
  const sim::SimCounters counters = sim_->counters();
  const Sample sample{sim_->time_s(), counters.alive, counters.exited, layer_m};

  const std::string time = absl::StrFormat("%.3f", sample.time_s);
  if (absl::Status s = layer_csv_.WriteRow({time, absl::StrCat(sample.particles),
                                            absl::StrCat(sample.exited),
                                            absl::StrFormat("%.4f", sample.layer_height_m)});
      !s.ok()) {
    return s;
  }
  for (size_t j = 0; j < profile.size(); ++j) {
    const double y_m = (static_cast<double>(j) + 0.5) * cell_m;
    if (absl::Status s = profile_csv_.WriteRow(
            {time, absl::StrFormat("%.4f", y_m), absl::StrFormat("%.4f", profile[j])});
        !s.ok()) {
      return s;
    }
  }
  series_.times_s.push_back(sample.time_s);
  series_.profiles.push_back(std::move(profile));
  series_.layer_height_m.push_back(sample.layer_height_m);
  samples_.push_back(sample);
  return absl::OkStatus();
}

absl::Status SimRunner::Run(std::ostream& table, std::ostream& progress) {
  const std::vector<uint64_t> sample_steps = SampleSteps();
  const uint64_t last_step = sample_steps.back();
  const double end_s = static_cast<double>(last_step) * sim_->params().dt_s;
  progress << absl::StreamFormat(
      "smoke-sim: %s, backend %s, %dx%dx%d cells of %.3f m, %.1f s simulated, %d samples\n",
      options_.scenario_path, sim_->solver().name(), sim_->cells().nx(), sim_->cells().ny(),
      sim_->cells().nz(), sim_->cells().cell_size_m(), end_s, sample_steps.size());

  const Clock::time_point start = Clock::now();
  double stepping_s = 0.0;
  double particle_steps = 0.0;
  Clock::time_point last_report = start;
  uint64_t next_report_step = (last_step + 9) / 10;
  for (const uint64_t target : sample_steps) {
    while (sim_->step_index() < target) {
      const Clock::time_point before = Clock::now();
      if (absl::Status s = sim_->Step(); !s.ok()) {
        return absl::Status(s.code(), absl::StrCat("step ", sim_->step_index(), " (t = ",
                                                   sim_->time_s(), " s): ", s.message()));
      }
      stepping_s += SecondsSince(before);
      particle_steps += static_cast<double>(sim_->solver().alive());
      const uint64_t step = sim_->step_index();
      if (step >= next_report_step || SecondsSince(last_report) >= 5.0) {
        const double wall_s = SecondsSince(start);
        progress << absl::StreamFormat(
            "  t = %7.1f / %.1f s (%3.0f%%)  %9d particles  wall %7.1f s  %6.2fx real time\n",
            sim_->time_s(), end_s, 100.0 * static_cast<double>(step) / static_cast<double>(last_step),
            sim_->solver().alive(), wall_s, Speed(sim_->time_s(), wall_s));
        last_report = Clock::now();
        while (next_report_step <= step) next_report_step += (last_step + 9) / 10;
      }
    }
    if (absl::Status s = TakeSample(); !s.ok()) return s;
  }
  if (absl::Status s = layer_csv_.Close(); !s.ok()) return s;
  if (absl::Status s = profile_csv_.Close(); !s.ok()) return s;
  const std::string png_path = (std::filesystem::path(options_.out_dir) / "profile.png").string();
  if (absl::Status s = report::WriteProfilePlotPng(series_, png_path); !s.ok()) return s;
  const double wall_s = SecondsSince(start);

  table << absl::StreamFormat("%10s %10s %10s %16s\n", "time_s", "particles", "exited",
                              "layer_height_m");
  for (size_t i = 0; i < samples_.size(); ++i) {
    if (i % 10 != 0 && i + 1 != samples_.size()) continue;
    const Sample& s = samples_[i];
    table << absl::StreamFormat("%10.1f %10d %10d %16.3f\n", s.time_s, s.particles, s.exited,
                                s.layer_height_m);
  }
  table << absl::StreamFormat(
      "simulated %.1f s in %.2f s wall (stepping %.2f s): %.2f simulated s per wall s, "
      "%.3g particle-steps/s, backend %s; outputs in %s\n",
      end_s, wall_s, stepping_s, Speed(end_s, wall_s),
      stepping_s > 0.0 ? particle_steps / stepping_s : 0.0, sim_->solver().name(),
      options_.out_dir);
  return absl::OkStatus();
}

}  // namespace smoke::tools
