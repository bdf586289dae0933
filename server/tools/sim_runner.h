// SimRunner: the body of the `smoke-sim` tool. Plays one scenario file offline for a given
// simulated time and writes what an instructor or a model developer looks at:
//
//   <out>/layer.csv    one row per sample:
//       time_s, particles, exited, layer_height_m, layer_height_thermal_m,
//       upper_temperature_c, lower_temperature_c, soot_in_room_kg, soot_exited_kg,
//       <fire>_hrr_kw for each fire, then for each probe <probe>_soot_kg_m3,
//       <probe>_visibility_m, <probe>_optical_density_per_m, <probe>_temperature_c,
//       <probe>_detector (0 or 1)
//   <out>/profile.csv  time_s,y_m,particles_per_cell,soot_kg_m3,temperature_c   one row per
//                      cell layer per sample
//   <out>/profile.png  the particle profile over time as a heat map (png_plot.h)
//
// Samples are taken at t = 0, every sample_every_s (rounded to the nearest step) and at the end.
// particles is the number alive in the room, exited the number that left through openings so
// far; every other column is a sim::RoomObservation field (room_observer.h defines them: the
// soot half-max interface, the Janssens-Tran thermal interface, horizontal means per layer,
// probe readings over the 3x3x3 cells around the probe).
//
//   absl::StatusOr<SimRunner> runner = SimRunner::Create(options);   // input errors
//   if (!runner.ok()) ...exit 2...
//   absl::Status status = runner->Run(std::cout, std::cerr);           // runtime errors
//
// Not thread-safe; one runner per run.
#ifndef SMOKE_SERVER_TOOLS_SIM_RUNNER_H_
#define SMOKE_SERVER_TOOLS_SIM_RUNNER_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "server/report/csv_writer.h"
#include "server/report/png_plot.h"
#include "server/sim/room_observer.h"
#include "server/sim/simulation.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::tools {

struct SimRunOptions {
  std::string scenario_path;  // a .textproto scenario
  double duration_s = 0.0;    // simulated seconds to run; finite and > 0
  std::string out_dir;        // created (with parents) if missing
  std::optional<smoke::v1::Backend> backend;  // overrides the scenario's settings.backend
  int threads = 0;            // solver worker threads; 0 = all cores
  double sample_every_s = 1.0;  // output sample interval; finite and > 0
};

// "reference", "cpu", "gpu" or "auto" (case-sensitive); InvalidArgument otherwise.
absl::StatusOr<smoke::v1::Backend> ParseBackend(absl::string_view name);

class SimRunner {
 public:
  // Checks the options, loads and validates the scenario (its errors carry file:line:col),
  // creates the simulation and the output directory, and opens the CSV files. Every error is
  // about the inputs or the output location, so nothing has run yet: InvalidArgument for bad
  // options or a bad scenario, NotFound / PermissionDenied for files, Unavailable for a backend
  // this machine cannot run.
  static absl::StatusOr<SimRunner> Create(const SimRunOptions& options);

  SimRunner(SimRunner&&) = default;
  SimRunner& operator=(SimRunner&&) = default;

  // Runs to duration_s, writing the samples as it goes; a progress line goes to `progress` about
  // every 10 % of the run or every 5 s of wall time; at the end the layer table (every 10th
  // sample and the last), for a building a table per space, and a summary line go to `table`. Errors: a solver failure, or a write
  // failure of an output file (with its path). Call once.
  absl::Status Run(std::ostream& table, std::ostream& progress);

 private:

  SimRunner(SimRunOptions options, std::unique_ptr<sim::Simulation> sim,
            std::unique_ptr<sim::RoomObserver> observer, report::CsvWriter layer_csv,
            report::CsvWriter profile_csv)
      : options_(std::move(options)),
        sim_(std::move(sim)),
        observer_(std::move(observer)),
        layer_csv_(std::move(layer_csv)),
        profile_csv_(std::move(profile_csv)) {}

  // The step indices at which samples are taken, increasing, first 0, last the final step.
  std::vector<uint64_t> SampleSteps() const;
  absl::Status TakeSample();
  // A building's per-space table: every 10th sample and the last, a row per space.
  void WriteSpaceTable(std::ostream& table) const;

  SimRunOptions options_;
  std::unique_ptr<sim::Simulation> sim_;
  std::unique_ptr<sim::RoomObserver> observer_;  // reads sim_'s cells
  report::CsvWriter layer_csv_;
  report::CsvWriter profile_csv_;
  report::ProfileSeries series_;
  std::vector<sim::RoomObservation> samples_;  // profiles dropped (they are in series_)
};

}  // namespace smoke::tools

#endif  // SMOKE_SERVER_TOOLS_SIM_RUNNER_H_
