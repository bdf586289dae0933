// The pieces of bench_pareto: the model settings one sweep point sets, the two error measures
// (against FDS and against a converged run of our own model), the converged run's cache, and the
// Pareto front of cost against error.
//
//   SweepConfig config{.cell_size_m = 0.25, .dt_s = 0.1, .rho0 = 4, .sample_levels = 1,
//                      .backend = smoke::v1::BACKEND_CPU};
//   absl::StatusOr<smoke::v1::Scenario> s = ApplySweepConfig(base, config);
//   FidelityResult run = *RunFidelityCase(*s, fds, options);
//   ErrorParts vs_fds = ErrorAgainst(run, CurvesOf(fds));
//   ErrorParts vs_conv = ErrorAgainst(run, converged_curves);
//
// Error against a reference (FDS, or the converged run; the same code for both), the mean of
// three fractions so that no unit dominates by its scale:
//   * layer: RMSE of the soot half-max layer height over the run (1 s samples from 1 s on;
//     FDS: z_soot50_mean_profile_m), as a fraction of the room height;
//   * soot: RMSE of the soot density at 1.8 m (mean of the two head probes) over the run,
//     divided by the RMS of the reference's curve (the whole curve rather than the end value
//     the fidelity target checks: one point can be crossed by chance; the end value's error is
//     EndSootError, a CSV column);
//   * vis10: the relative error of the time visibility at 1.8 m first falls below 10 m, mean of
//     the two probes (1 when exactly one of the two never falls below 10 m).
// These are the quantities the fidelity targets bound (docs/physics.md), without the pass/fail
// thresholds.
//
// Pure functions, except the cache (files). Not thread-safe where it touches files.
#ifndef SMOKE_BENCH_PARETO_PARETO_SWEEP_H_
#define SMOKE_BENCH_PARETO_PARETO_SWEEP_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "bench/fidelity/fds_reference.h"
#include "bench/fidelity/fidelity_case.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::bench {

// The settings one sweep point varies; everything else keeps the scenario's value.
struct SweepConfig {
  double cell_size_m = 0.25;  // room.cell_size_m (the FDS scenarios' grid)
  double dt_s = 0.1;          // settings.dt_s
  double rho0 = 4.0;          // settings.target_particles_per_cell
  int sample_levels = 2;      // settings.sample_levels
  smoke::v1::Backend backend = smoke::v1::BACKEND_CPU;

  // "h=0.25 dt=0.1 rho0=4 L2 cpu".
  std::string Label() const;
  // A file-name-safe form of the model settings (not the backend): "h0.25_dt0.1_rho4_L2".
  std::string Key() const;
  bool SameModel(const SweepConfig& other) const;
};

// The model's defaults (scenario.proto, the sim's ModelParams) on the FDS scenarios' grid.
SweepConfig DefaultSweepConfig();

// "cpu", "reference", "gpu", "auto".
const char* BackendName(smoke::v1::Backend backend);

// `base` with `config`'s settings (and particle_budget raised to 20 M, so that no run pauses its
// emission at the default 1 M cap). InvalidArgument when the grid of that cell size misses a room
// extent by more than half a cell or the scenario's own grid's shortfall (it would silently cut
// the room short) or the settings fail validation.
absl::StatusOr<smoke::v1::Scenario> ApplySweepConfig(const smoke::v1::Scenario& base,
                                                     const SweepConfig& config);

// The curves of one run that the converged comparison needs.
struct RunCurves {
  Series layer_m;            // soot half-max layer height
  Series soot_head_kg_m3;    // soot density at 1.8 m, mean of the two head probes
  Series visibility_m[2];    // visibility at the two head probes
};

RunCurves CurvesOf(const FidelityResult& run);
// FDS's curves: z_soot50, the mean of soot_head_loc1/2, visibility_loc1/2.
RunCurves CurvesOf(const FdsReference& fds);

struct ErrorParts {
  double layer = 0.0;   // layer height RMSE / room height
  double soot = 0.0;    // see the header comment
  double vis10 = 0.0;
  double Combined() const { return (layer + soot + vis10) / 3.0; }
};

ErrorParts ErrorAgainst(const FidelityResult& run, const RunCurves& reference);
// |ours - FDS| / FDS of the soot density at 1.8 m at the end (the fidelity target's measure).
double EndSootError(const FidelityResult& run);

// The converged run's cache: one CSV (t_s,layer_m,soot_head_kg_m3,vis1_m,vis2_m) per case,
// settings, duration and scenario content, so that a changed scenario or setting never reads a
// stale file (a changed model does: pass --recompute_converged after model changes).
std::string ConvergedCachePath(const std::string& dir, const std::string& case_name,
                               const smoke::v1::Scenario& scenario, const SweepConfig& config,
                               double duration_s);
// NotFound when the file is missing, DataLoss when it is malformed.
absl::StatusOr<RunCurves> ReadCurves(const std::string& path);
absl::Status WriteCurves(const RunCurves& curves, const std::string& path);

// One point for the front: lower is better on both.
struct CostError {
  double cost = 0.0;
  double error = 0.0;
};

// The indices of the points that dominate point i: no slower and no less accurate, and strictly
// better in one of the two. Point i is on the Pareto front when the list is empty.
std::vector<int> Dominators(const std::vector<CostError>& points, int i);

}  // namespace smoke::bench

#endif  // SMOKE_BENCH_PARETO_PARETO_SWEEP_H_
