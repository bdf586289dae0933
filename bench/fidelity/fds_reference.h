// FdsReference: the FDS results of one reference case (shared/reference/fds/<case>/, whose
// README defines every column), read from its CSV files, as time series to compare with.
//
//   absl::StatusOr<FdsReference> fds = FdsReference::Load("../shared/reference/fds/door");
//   double z = fds->soot50_m.At(60.0);  // linear between the FDS output times
//
// Errors: NotFound for a missing file, DataLoss for a malformed one (file:line and the column).
#ifndef SMOKE_BENCH_FIDELITY_FDS_REFERENCE_H_
#define SMOKE_BENCH_FIDELITY_FDS_REFERENCE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace smoke::bench {

// A sampled time series, times strictly increasing.
struct Series {
  std::vector<double> t_s;
  std::vector<double> value;
  // Linear interpolation; the end values hold outside the range. NaN when empty.
  double At(double t) const;
  // The first time the series falls below `threshold` (linear between samples); NaN if never.
  double FirstBelow(double threshold) const;
  // The first time it falls below `threshold` and stays below for at least `hold_s` (every
  // sample in [t, t + hold_s] below; a run that ends below within hold_s counts when it
  // stays below to its end); NaN if never. A transient dip (a puff at one device) does not
  // count.
  double FirstBelowFor(double threshold, double hold_s) const;
};

// One space of a building case (the spaces layout): its soot-50 % interface.
struct SpaceSeries {
  std::string name;  // the column prefix of spaces_layer.csv: <name>_z_soot50_m
  Series soot50_m;
};

// Two layouts, as the case folders hold them. Single space: layer_height.csv,
// layer_temperature.csv, visibility.csv, room_totals.csv, the devices loc1 and loc2. Spaces (a
// building, when the folder has spaces_layer.csv and no layer_height.csv): spaces_layer.csv
// gives each space's <space>_z_soot50_m, and for the first device z_int_<dev>_m and
// T_upper_<dev>_C; visibility.csv gives visibility_<dev>_m and soot_head_<dev>_kg_m3 for the
// two devices asked for; soot_in_room_kg is the sum of flows.csv's sootmass_*_kg.
struct FdsReference {
  std::string name;
  std::vector<SpaceSeries> spaces;  // the spaces layout only (else empty)
  Series soot50_m;        // layer_height.csv z_soot50_mean_profile_m (spaces: the first's)
  Series zint_locmean_m;  // layer_height.csv z_int_locmean_m (FDS LAYER HEIGHT, mean of 3;
                          // spaces: at the first device)
  Series zint_mean_t_m;   // layer_height.csv z_int_of_mean_T_profile_m (empty where absent)
  Series upper_c;         // layer_temperature.csv, mean of T_upper_loc1..3_C (spaces: at the
                          // first device)
  Series visibility_m[2];  // visibility.csv visibility_loc1_m, visibility_loc2_m
  Series soot_head_kg_m3[2];  // visibility.csv soot_head_loc1_kg_m3, soot_head_loc2_kg_m3
  Series soot_in_room_kg;  // room_totals.csv soot_mass_in_room_kg

  // `devices`: the two visibility devices (single space: loc1 and loc2 whatever is asked).
  static absl::StatusOr<FdsReference> Load(
      const std::string& case_dir, const std::vector<std::string>& devices = {"loc1", "loc2"});
};

// A numeric CSV file: a header line of column names, then rows of numbers.
struct NumericCsv {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  static absl::StatusOr<NumericCsv> Read(const std::string& path);
  // The column called `name`; NotFound if absent.
  absl::StatusOr<std::vector<double>> Column(const std::string& name) const;
};

}  // namespace smoke::bench

#endif  // SMOKE_BENCH_FIDELITY_FDS_REFERENCE_H_
