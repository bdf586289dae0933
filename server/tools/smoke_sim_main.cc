// smoke-sim: runs one scenario offline and writes its layer table, profile and plot. The work
// is in sim_runner.h; this file parses the flags and maps errors to exit codes.
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "server/tools/sim_runner.h"

ABSL_FLAG(std::string, scenario, "", "Scenario file (.textproto, see scenarios/README.md). Required.");
ABSL_FLAG(double, duration_s, 0.0, "Simulated time to run, in seconds (> 0). Required.");
ABSL_FLAG(std::string, out, "",
          "Output directory, created if missing; receives layer.csv, profile.csv and "
          "profile.png (existing files of those names are replaced). Required.");
ABSL_FLAG(std::string, backend, "",
          "Solver backend: reference (the formula as written, one thread, slow), cpu "
          "(optimised, multi-threaded), gpu, or auto (fastest available). Default: the "
          "scenario's settings.backend.");
ABSL_FLAG(int32_t, threads, 0, "Worker threads for the cpu backend; 0 = all cores.");
ABSL_FLAG(double, sample_every_s, 1.0,
          "Simulated seconds between output samples (rounded to whole time steps); samples "
          "are also taken at t = 0 and at the end.");

namespace {

constexpr int kExitRuntimeError = 1;
constexpr int kExitBadInput = 2;

constexpr char kUsage[] = R"(runs a smoke scenario offline and writes its results.

Usage:
  smoke-sim --scenario FILE --duration_s T --out DIR [--backend reference|cpu|gpu|auto]
            [--threads N] [--sample_every_s S]

Example:
  smoke-sim --scenario scenarios/closed-room.textproto --duration_s 60 --out out/closed-room

Outputs, in DIR:
  layer.csv    one row per sample: time_s, particles (alive in the room), exited (left through
               openings so far), layer_height_m (where the horizontally averaged soot profile,
               scanned down from the ceiling, first falls below half its maximum; the room
               height while no layer has formed), layer_height_thermal_m, upper_temperature_c,
               lower_temperature_c (Janssens-Tran two-zone reduction of the temperature
               profile, as FDS's LAYER HEIGHT), soot_in_room_kg, soot_exited_kg, then
               <fire>_hrr_kw per fire and <probe>_soot_kg_m3, _visibility_m,
               _optical_density_per_m, _temperature_c, _detector per probe (docs/physics.md),
               <opening>_smoke_out_kg_per_s, _smoke_in_kg_per_s per opening (the soot that
               crossed it since the previous sample: out of the room or from its first space
               into its second, and back);
               a building (room.spaces) adds <space>_layer_height_m, _layer_height_thermal_m,
               _upper_temperature_c, _lower_temperature_c, _soot_kg per space, each read
               over that space's cells alone (the room-wide columns then span every space).
  profile.csv  time_s,y_m,particles_per_cell,soot_kg_m3,temperature_c,space: one row per cell
               layer of each space per sample; y_m is the layer's cell-centre height, the rest
               its means over the space's free cells.
  profile.png  heat map of profile.csv: x = time (s, one column per sample, tick labels in
               seconds), y = height (m, floor at the bottom, ceiling at the top), colour =
               particles per cell (viridis, dark = 0, yellow = the run's maximum; colour bar
               at the right). The white line is layer_height_m.
Progress goes to stderr; the layer table (every 10th sample and the last), for a building
one per space, and a summary (wall
time, simulated seconds per wall second, particle-steps per second) go to stdout.

Exit status: 0 success; 2 a missing or invalid flag value, a scenario that does not load or
validate (the message gives file:line:col) or an output directory that cannot be created; 1 a
failure while running. (Abseil's flag parser itself exits 1 after --help and for an unknown
flag or a value of the wrong type.)
)";

int Fail(int code, const std::string& message) {
  std::cerr << "smoke-sim: " << message << "\n";
  return code;
}

// --help lists the flags of this file: absl's default only matches a file named after the
// binary ("smoke-sim.cc").
bool IsOurFlagFile(absl::string_view filename) {
  return absl::EndsWith(filename, "smoke_sim_main.cc");
}

}  // namespace

int main(int argc, char** argv) {
  absl::FlagsUsageConfig usage_config;
  usage_config.contains_helpshort_flags = IsOurFlagFile;
  usage_config.contains_help_flags = IsOurFlagFile;
  absl::SetFlagsUsageConfig(usage_config);
  absl::SetProgramUsageMessage(kUsage);
  const std::vector<char*> rest = absl::ParseCommandLine(argc, argv);
  if (rest.size() > 1) {
    return Fail(kExitBadInput,
                absl::StrCat("unexpected arguments: ",
                             absl::StrJoin(rest.begin() + 1, rest.end(), " "), " (see --help)"));
  }

  smoke::tools::SimRunOptions options;
  options.scenario_path = absl::GetFlag(FLAGS_scenario);
  options.duration_s = absl::GetFlag(FLAGS_duration_s);
  options.out_dir = absl::GetFlag(FLAGS_out);
  options.threads = absl::GetFlag(FLAGS_threads);
  options.sample_every_s = absl::GetFlag(FLAGS_sample_every_s);
  if (const std::string backend = absl::GetFlag(FLAGS_backend); !backend.empty()) {
    absl::StatusOr<smoke::v1::Backend> parsed = smoke::tools::ParseBackend(backend);
    if (!parsed.ok()) return Fail(kExitBadInput, std::string(parsed.status().message()));
    options.backend = *parsed;
  }

  absl::StatusOr<smoke::tools::SimRunner> runner = smoke::tools::SimRunner::Create(options);
  if (!runner.ok()) {
    const absl::string_view message = runner.status().message();
    return Fail(kExitBadInput, absl::StartsWith(message, "--")
                                   ? absl::StrCat(message, " (see --help)")
                                   : std::string(message));
  }
  if (absl::Status status = runner->Run(std::cout, std::cerr); !status.ok()) {
    return Fail(kExitRuntimeError, std::string(status.message()));
  }
  return EXIT_SUCCESS;
}
