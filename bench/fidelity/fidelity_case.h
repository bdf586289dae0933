// Fidelity case: one FDS reference case run by our model and scored against FDS, the body of
// bench_fidelity and of bench_pareto's error axis.
//
//   absl::StatusOr<FidelityResult> r = RunFidelityCase(scenario, fds, {.duration_s = 180});
//   r->layer_rmse_m ...
//
// The scenario's first two probes named head_<device> stand for the FDS visibility devices
// (visibility.csv loc1, loc2 of a single space; <device> of a building); each is read as
// sim::RoomObserver reads probes. In a building case (FdsReference::spaces) the layer score is
// the RMS over the FDS spaces of our space of the same name against theirs, and the
// temperatures (upper rise, inversion, thermal interface) are read in the space of the first
// scored probe, against FDS at its device.
//
// Scores (the targets in brackets):
//   * layer_rmse_m: RMSE of our layer_height_m against FDS z_soot50_mean_profile_m, over the
//     samples from the first second to the end (a building: over its spaces too) [<= 10 % of
//     the room height];
//   * vis10_s[i]: the first time visibility at probe i falls below 10 m and stays below for
//     10 s (Series::FirstBelowFor), ours and FDS's [within 15 %];
//   * end soot at 1.8 m: the mean of the two probes at the end [within 25 %];
//   * upper-layer temperature rise: the mean over t >= 30 s of the upper temperature less
//     ambient (ours: RoomObserver's two-zone upper temperature; FDS: UPPER TEMPERATURE, mean of
//     its columns) [within 20 %];
//   * temperature inversion: the deepest inversion in the layer (above the soot-50 % interface)
//     from kTemperatureFromS on, in cell layers: the largest m such that some cell layer is
//     more than kInversionK warmer than the one m layers above it [<= 1 cell];
//   * speed: simulated seconds per wall second of stepping and observing (bench_fidelity times
//     each case at 0.25 m cells, where its target holds) [>= 100 up to 100 m3,
//     >= 20 up to 1000 m3], with cell-steps and particle-steps per wall second.
#ifndef SMOKE_BENCH_FIDELITY_FIDELITY_CASE_H_
#define SMOKE_BENCH_FIDELITY_FIDELITY_CASE_H_

#include <string>
#include <vector>

#include "absl/strings/string_view.h"

#include "absl/status/statusor.h"
#include "bench/fidelity/fds_reference.h"
#include "smoke/v1/scenario.pb.h"

namespace smoke::bench {

// The visibility rule: below kVisibilityLimitM for at least kVisibilityHoldS.
inline constexpr double kVisibilityLimitM = 10.0;
inline constexpr double kVisibilityHoldS = 10.0;
// The upper-temperature rise is averaged from this time on (before it there is hardly a layer).
inline constexpr double kTemperatureFromS = 30.0;
inline constexpr double kAmbientC = 20.0;
inline constexpr double kInversionK = 1.0;

// The scored probes' name prefix, and the FDS devices they stand for (the rest of the name), in
// scenario order; at most two.
inline constexpr absl::string_view kProbePrefix = "head_";
std::vector<std::string> ScoredDevices(const smoke::v1::Scenario& scenario);

struct FidelityOptions {
  double duration_s = 180.0;
  double sample_every_s = 1.0;
  int threads = 0;
};

struct FidelitySample {
  double t_s = 0.0;
  double layer_m = 0.0;
  double thermal_m = 0.0;
  double upper_c = 0.0;
  double visibility_m[2] = {0.0, 0.0};
  double soot_head_kg_m3[2] = {0.0, 0.0};
  double soot_in_room_kg = 0.0;
  int64_t particles = 0;
  int inversion_cells = 0;  // the deepest inversion in the layer at this instant
  std::vector<double> space_layer_m;  // a building: per FDS space (FdsReference::spaces)
};

struct FidelityResult {
  std::vector<FidelitySample> samples;
  double room_height_m = 0.0;
  double layer_rmse_m = 0.0;
  double thermal_rmse_m = 0.0;  // against FDS z_int_locmean_m
  double ours_vis10_s[2] = {0.0, 0.0};  // NaN: never below 10 m
  double fds_vis10_s[2] = {0.0, 0.0};
  double ours_end_soot_kg_m3 = 0.0;
  double fds_end_soot_kg_m3 = 0.0;
  double ours_rise_k = 0.0;  // mean upper-layer temperature rise, t >= kTemperatureFromS
  int inversion_cells = 0;   // the deepest inversion in the layer, t >= kTemperatureFromS
  double inversion_share = 0.0;  // of those samples, the share with one deeper than a cell
  double fds_rise_k = 0.0;
  double room_volume_m3 = 0.0;
  double wall_s = 0.0;
  double speed = 0.0;  // simulated s per wall s
  double cell_steps_per_s = 0.0;      // free cells x steps, per wall s
  double particle_steps_per_s = 0.0;  // particles moved x steps, per wall s
  int compression_iterations_max = 0;  // the compression flow's largest solve
  const char* backend = "";
};

// Errors: an invalid scenario (InvalidArgument), a backend this machine lacks (Unavailable), a
// solver failure; FailedPrecondition when the scenario lacks the head_loc1 / head_loc2 probes.
absl::StatusOr<FidelityResult> RunFidelityCase(const smoke::v1::Scenario& scenario,
                                               const FdsReference& fds,
                                               const FidelityOptions& options);

}  // namespace smoke::bench

#endif  // SMOKE_BENCH_FIDELITY_FIDELITY_CASE_H_
