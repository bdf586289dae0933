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
  std::vector<std::string> layer_columns = {
      "time_s",         "particles",           "exited",
      "layer_height_m", "layer_height_thermal_m", "upper_temperature_c",
      "lower_temperature_c", "soot_in_room_kg", "soot_exited_kg"};
  for (const smoke::v1::Fire& fire : scenario->fires()) {
    layer_columns.push_back(absl::StrCat(fire.name(), "_hrr_kw"));
  }
  for (const smoke::v1::Probe& probe : scenario->probes()) {
    for (const char* column : {"_soot_kg_m3", "_visibility_m", "_optical_density_per_m",
                               "_temperature_c", "_detector"}) {
      layer_columns.push_back(absl::StrCat(probe.name(), column));
    }
  }
  // The smoke through each opening, both ways (sim/opening_flow.h).
  for (const sim::CellMap::OpeningGeometry& opening : (*sim)->cells().openings()) {
    layer_columns.push_back(absl::StrCat(opening.name, "_smoke_out_kg_per_s"));
    layer_columns.push_back(absl::StrCat(opening.name, "_smoke_in_kg_per_s"));
  }
  // A building: a column set per space.
  const std::vector<sim::CellMap::Space>& spaces = (*sim)->cells().spaces();
  if (spaces.size() > 1) {
    for (const sim::CellMap::Space& space : spaces) {
      for (const char* column : {"_layer_height_m", "_layer_height_thermal_m",
                                 "_upper_temperature_c", "_lower_temperature_c", "_soot_kg"}) {
        layer_columns.push_back(absl::StrCat(space.name, column));
      }
    }
  }
  absl::StatusOr<report::CsvWriter> layer_csv =
      report::CsvWriter::Open((out / "layer.csv").string(), layer_columns);
  if (!layer_csv.ok()) return layer_csv.status();
  absl::StatusOr<report::CsvWriter> profile_csv = report::CsvWriter::Open(
      (out / "profile.csv").string(),
      {"time_s", "y_m", "particles_per_cell", "soot_kg_m3", "temperature_c", "space"});
  if (!profile_csv.ok()) return profile_csv.status();

  auto observer = std::make_unique<sim::RoomObserver>(scenario->probes(), (*sim)->cells());
  SimRunner runner(options, *std::move(sim), std::move(observer), *std::move(layer_csv),
                   *std::move(profile_csv));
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
  absl::StatusOr<sim::RoomObservation> seen = observer_->Observe(*sim_);
  if (!seen.ok()) return seen.status();
  const std::string time = absl::StrFormat("%.3f", seen->time_s);
  std::vector<std::string> row = {time,
                                  absl::StrCat(seen->counters.alive),
                                  absl::StrCat(seen->counters.exited),
                                  absl::StrFormat("%.4f", seen->layer_height_m),
                                  absl::StrFormat("%.4f", seen->layer_height_thermal_m),
                                  absl::StrFormat("%.2f", seen->upper_temperature_c),
                                  absl::StrFormat("%.2f", seen->lower_temperature_c),
                                  absl::StrFormat("%.6g", seen->soot.in_room_kg),
                                  absl::StrFormat("%.6g", seen->soot.exited_kg)};
  for (const sim::FireReading& fire : seen->fires) {
    row.push_back(absl::StrFormat("%.2f", fire.hrr_kw));
  }
  for (const sim::ProbeObservation& probe : seen->probes) {
    row.push_back(absl::StrFormat("%.6g", probe.soot_kg_m3));
    row.push_back(absl::StrFormat("%.4f", probe.visibility_m));
    row.push_back(absl::StrFormat("%.6g", probe.optical_density_per_m));
    row.push_back(absl::StrFormat("%.2f", probe.temperature_c));
    row.push_back(probe.detector_activated ? "1" : "0");
  }
  for (const sim::OpeningFlow& flow : seen->openings) {
    row.push_back(absl::StrFormat("%.6g", flow.out_kg_per_s));
    row.push_back(absl::StrFormat("%.6g", flow.in_kg_per_s));
  }
  if (seen->spaces.size() > 1) {
    for (const sim::SpaceObservation& space : seen->spaces) {
      row.push_back(absl::StrFormat("%.4f", space.layer_height_m));
      row.push_back(absl::StrFormat("%.4f", space.layer_height_thermal_m));
      row.push_back(absl::StrFormat("%.2f", space.upper_temperature_c));
      row.push_back(absl::StrFormat("%.2f", space.lower_temperature_c));
      row.push_back(absl::StrFormat("%.6g", space.soot_kg));
    }
  }
  if (absl::Status s = layer_csv_.WriteRow(row); !s.ok()) return s;
  for (sim::SpaceObservation& space : seen->spaces) {
    for (const sim::ProfileLayer& layer : space.profile) {
      if (absl::Status s = profile_csv_.WriteRow(
              {time, absl::StrFormat("%.4f", layer.y_m),
               absl::StrFormat("%.4f", layer.particles_per_cell),
               absl::StrFormat("%.6g", layer.soot_kg_m3),
               absl::StrFormat("%.2f", layer.temperature_c), space.name});
          !s.ok()) {
        return s;
      }
    }
    space.profile.clear();  // kept only in the series
  }
  std::vector<double> profile;
  profile.reserve(seen->profile.size());
  for (const sim::ProfileLayer& layer : seen->profile) profile.push_back(layer.particles_per_cell);
  series_.times_s.push_back(seen->time_s);
  series_.profiles.push_back(std::move(profile));
  series_.layer_height_m.push_back(seen->layer_height_m);
  seen->profile.clear();
  samples_.push_back(*std::move(seen));
  return absl::OkStatus();
}

void SimRunner::WriteSpaceTable(std::ostream& table) const {
  table << absl::StreamFormat("%8s %-16s %9s %9s %8s %8s %10s\n", "time_s", "space", "layer_m",
                              "thermal_m", "upper_c", "lower_c", "soot_g");
  for (size_t i = 0; i < samples_.size(); ++i) {
    if (i % 10 != 0 && i + 1 != samples_.size()) continue;
    for (const sim::SpaceObservation& space : samples_[i].spaces) {
      table << absl::StreamFormat("%8.1f %-16s %9.3f %9.3f %8.1f %8.1f %10.3f\n",
                                  samples_[i].time_s, space.name, space.layer_height_m,
                                  space.layer_height_thermal_m, space.upper_temperature_c,
                                  space.lower_temperature_c, 1000.0 * space.soot_kg);
    }
  }
}

absl::Status SimRunner::Run(std::ostream& table, std::ostream& progress) {
  const std::vector<uint64_t> sample_steps = SampleSteps();
  const uint64_t last_step = sample_steps.back();
  const double end_s = static_cast<double>(last_step) * sim_->params().dt_s;
  progress << absl::StreamFormat(
      "smoke-sim: %s, backend %s, %dx%dx%d cells of %.3f m, %.1f s simulated, %d samples\n",
      options_.scenario_path, sim_->solver().name(), sim_->cells().nx(), sim_->cells().ny(),
      sim_->cells().nz(), sim_->cells().cell_size_m(), end_s, sample_steps.size());
  if (sim_->budget_short()) {
    progress << absl::StreamFormat(
        "smoke-sim: warning: the particle budget (%d) is below the room's free cells: even at "
        "rho0 = 1 the room cannot fill, and emission will be refused before it does\n",
        sim_->params().particle_budget);
  } else if (sim_->rho0_lowered()) {
    progress << absl::StreamFormat(
        "smoke-sim: rho0 lowered from %g to %.3g particles per cell so that the room full of smoke "
        "fits the particle budget (%d); each particle stands for more gas\n",
        sim_->scenario_rho0(), sim_->params().target_particles_per_cell,
        sim_->params().particle_budget);
  }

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

  table << absl::StreamFormat("%8s %9s %8s %9s %9s %8s", "time_s", "particles", "exited",
                              "layer_m", "thermal_m", "upper_c");
  for (const sim::ProbeObservation& probe : samples_.front().probes) {
    table << absl::StreamFormat(" %16s", absl::StrCat(probe.name, "_vis_m"));
  }
  table << "\n";
  for (size_t i = 0; i < samples_.size(); ++i) {
    if (i % 10 != 0 && i + 1 != samples_.size()) continue;
    const sim::RoomObservation& s = samples_[i];
    table << absl::StreamFormat("%8.1f %9d %8d %9.3f %9.3f %8.1f", s.time_s, s.counters.alive,
                                s.counters.exited, s.layer_height_m, s.layer_height_thermal_m,
                                s.upper_temperature_c);
    for (const sim::ProbeObservation& probe : s.probes) {
      table << absl::StreamFormat(" %16.2f", probe.visibility_m);
    }
    table << "\n";
  }
  if (samples_.front().spaces.size() > 1) WriteSpaceTable(table);
  for (const sim::ProbeObservation& probe : samples_.back().probes) {
    if (probe.detector_activated_s.has_value()) {
      table << absl::StreamFormat("detector at %s activated at %.1f s\n", probe.name,
                                  *probe.detector_activated_s);
    } else {
      table << absl::StreamFormat("detector at %s did not activate\n", probe.name);
    }
  }
  const sim::SootBudget& soot = samples_.back().soot;
  table << absl::StreamFormat("soot: %.4g kg produced, %.4g kg in the room, %.4g kg left\n",
                              soot.produced_kg, soot.in_room_kg, soot.exited_kg);
  table << absl::StreamFormat(
      "simulated %.1f s in %.2f s wall (stepping %.2f s): %.2f simulated s per wall s, "
      "%.3g particle-steps/s, backend %s; outputs in %s\n",
      end_s, wall_s, stepping_s, Speed(end_s, wall_s),
      stepping_s > 0.0 ? particle_steps / stepping_s : 0.0, sim_->solver().name(),
      options_.out_dir);
  return absl::OkStatus();
}

}  // namespace smoke::tools
