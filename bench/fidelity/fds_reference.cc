#include "bench/fidelity/fds_reference.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace smoke::bench {

double Series::At(double t) const {
  if (t_s.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (t <= t_s.front()) return value.front();
  if (t >= t_s.back()) return value.back();
  size_t hi = 1;
  while (t_s[hi] < t) ++hi;
  const double f = (t - t_s[hi - 1]) / (t_s[hi] - t_s[hi - 1]);
  return value[hi - 1] + f * (value[hi] - value[hi - 1]);
}

double Series::FirstBelow(double threshold) const {
  for (size_t i = 0; i < value.size(); ++i) {
    if (value[i] >= threshold) continue;
    if (i == 0) return t_s[0];
    const double f = (value[i - 1] - threshold) / (value[i - 1] - value[i]);
    return t_s[i - 1] + f * (t_s[i] - t_s[i - 1]);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double Series::FirstBelowFor(double threshold, double hold_s) const {
  for (size_t i = 0; i < value.size(); ++i) {
    if (value[i] >= threshold) continue;
    const double start = i == 0 ? t_s[0]
                                : t_s[i - 1] + (value[i - 1] - threshold) /
                                                   (value[i - 1] - value[i]) * (t_s[i] - t_s[i - 1]);
    size_t j = i;
    while (j < value.size() && value[j] < threshold) ++j;
    // Below from start to t_s[j - 1]; it held if that spans hold_s or reaches the end.
    if (j == value.size() || t_s[j - 1] - start >= hold_s) return start;
    i = j;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

absl::StatusOr<NumericCsv> NumericCsv::Read(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  NumericCsv csv;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    absl::string_view text = absl::StripAsciiWhitespace(line);
    if (text.empty()) continue;
    std::vector<std::string> cells = absl::StrSplit(text, ',');
    if (csv.columns.empty()) {
      csv.columns = std::move(cells);
      continue;
    }
    if (cells.size() != csv.columns.size()) {
      return absl::DataLossError(absl::StrCat(path, ":", line_no, ": ", cells.size(),
                                              " values for ", csv.columns.size(), " columns"));
    }
    std::vector<double> row(cells.size());
    for (size_t c = 0; c < cells.size(); ++c) {
      if (!absl::SimpleAtod(cells[c], &row[c])) {
        return absl::DataLossError(absl::StrCat(path, ":", line_no, ": column ", csv.columns[c],
                                                ": not a number: \"", cells[c], "\""));
      }
    }
    csv.rows.push_back(std::move(row));
  }
  if (csv.columns.empty()) return absl::DataLossError(absl::StrCat(path, ": empty file"));
  return csv;
}

absl::StatusOr<std::vector<double>> NumericCsv::Column(const std::string& name) const {
  for (size_t c = 0; c < columns.size(); ++c) {
    if (columns[c] != name) continue;
    std::vector<double> out;
    out.reserve(rows.size());
    for (const std::vector<double>& row : rows) out.push_back(row[c]);
    return out;
  }
  return absl::NotFoundError(absl::StrCat("no column \"", name, "\""));
}

namespace {

// The series `column` of `csv` against its time_s column; a column that is the mean of several
// when `columns` has more than one.
absl::StatusOr<Series> SeriesOf(const NumericCsv& csv, const std::string& path,
                                const std::vector<std::string>& columns) {
  Series s;
  absl::StatusOr<std::vector<double>> t = csv.Column("time_s");
  if (!t.ok()) return absl::DataLossError(absl::StrCat(path, ": ", t.status().message()));
  s.t_s = *std::move(t);
  s.value.assign(s.t_s.size(), 0.0);
  for (const std::string& name : columns) {
    absl::StatusOr<std::vector<double>> v = csv.Column(name);
    if (!v.ok()) return absl::DataLossError(absl::StrCat(path, ": ", v.status().message()));
    for (size_t i = 0; i < v->size(); ++i) {
      s.value[i] += (*v)[i] / static_cast<double>(columns.size());
    }
  }
  return s;
}

}  // namespace

namespace {

struct Want {
  const char* file;
  std::vector<std::string> columns;
  Series* out;
  bool optional = false;  // absent: the series stays empty
};

absl::Status ReadWants(const std::string& case_dir, const std::vector<Want>& wants) {
  for (const Want& want : wants) {
    const std::string path = absl::StrCat(case_dir, "/", want.file);
    absl::StatusOr<NumericCsv> csv = NumericCsv::Read(path);
    if (!csv.ok()) return csv.status();
    if (want.optional && !csv->Column(want.columns.front()).ok()) continue;
    absl::StatusOr<Series> s = SeriesOf(*csv, path, want.columns);
    if (!s.ok()) return s.status();
    *want.out = *std::move(s);
  }
  return absl::OkStatus();
}

// The spaces layout (see the header).
absl::Status LoadSpaces(const std::string& case_dir, const std::vector<std::string>& devices,
                        FdsReference* ref) {
  if (devices.size() != 2) return absl::InvalidArgumentError("two devices are needed");
  const std::string layer_path = case_dir + "/spaces_layer.csv";
  absl::StatusOr<NumericCsv> layer = NumericCsv::Read(layer_path);
  if (!layer.ok()) return layer.status();
  constexpr absl::string_view kSoot50 = "_z_soot50_m";
  for (const std::string& column : layer->columns) {
    if (!absl::EndsWith(column, kSoot50)) continue;
    SpaceSeries space;
    space.name = column.substr(0, column.size() - kSoot50.size());
    absl::StatusOr<Series> s = SeriesOf(*layer, layer_path, {column});
    if (!s.ok()) return s.status();
    space.soot50_m = *std::move(s);
    ref->spaces.push_back(std::move(space));
  }
  if (ref->spaces.empty()) {
    return absl::DataLossError(absl::StrCat(layer_path, ": no <space>_z_soot50_m column"));
  }
  ref->soot50_m = ref->spaces.front().soot50_m;
  absl::StatusOr<NumericCsv> flows = NumericCsv::Read(case_dir + "/flows.csv");
  if (!flows.ok()) return flows.status();
  std::vector<std::string> soot_columns;
  for (const std::string& column : flows->columns) {
    if (absl::StartsWith(column, "sootmass_") && absl::EndsWith(column, "_kg")) {
      soot_columns.push_back(column);
    }
  }
  if (!soot_columns.empty()) {
    absl::StatusOr<Series> s = SeriesOf(*flows, case_dir + "/flows.csv", soot_columns);
    if (!s.ok()) return s.status();
    ref->soot_in_room_kg = *std::move(s);
    // SeriesOf averages; the room's soot is the sum.
    for (double& v : ref->soot_in_room_kg.value) v *= static_cast<double>(soot_columns.size());
  }
  return ReadWants(
      case_dir,
      {{"spaces_layer.csv", {absl::StrCat("z_int_", devices[0], "_m")}, &ref->zint_locmean_m},
       {"spaces_layer.csv", {absl::StrCat("T_upper_", devices[0], "_C")}, &ref->upper_c},
       {"visibility.csv", {absl::StrCat("visibility_", devices[0], "_m")}, &ref->visibility_m[0]},
       {"visibility.csv", {absl::StrCat("visibility_", devices[1], "_m")}, &ref->visibility_m[1]},
       {"visibility.csv", {absl::StrCat("soot_head_", devices[0], "_kg_m3")},
        &ref->soot_head_kg_m3[0]},
       {"visibility.csv", {absl::StrCat("soot_head_", devices[1], "_kg_m3")},
        &ref->soot_head_kg_m3[1]}});
}

}  // namespace

absl::StatusOr<FdsReference> FdsReference::Load(const std::string& case_dir,
                                                const std::vector<std::string>& devices) {
  FdsReference ref;
  ref.name = case_dir;
  if (!std::filesystem::exists(case_dir + "/layer_height.csv") &&
      std::filesystem::exists(case_dir + "/spaces_layer.csv")) {
    if (absl::Status st = LoadSpaces(case_dir, devices, &ref); !st.ok()) return st;
    return ref;
  }
  const std::vector<Want> wants = {
      {"layer_height.csv", {"z_soot50_mean_profile_m"}, &ref.soot50_m},
      {"layer_height.csv", {"z_int_locmean_m"}, &ref.zint_locmean_m},
      {"layer_height.csv", {"z_int_of_mean_T_profile_m"}, &ref.zint_mean_t_m, true},
      {"layer_temperature.csv", {"T_upper_loc1_C", "T_upper_loc2_C", "T_upper_loc3_C"},
       &ref.upper_c},
      {"visibility.csv", {"visibility_loc1_m"}, &ref.visibility_m[0]},
      {"visibility.csv", {"visibility_loc2_m"}, &ref.visibility_m[1]},
      {"visibility.csv", {"soot_head_loc1_kg_m3"}, &ref.soot_head_kg_m3[0]},
      {"visibility.csv", {"soot_head_loc2_kg_m3"}, &ref.soot_head_kg_m3[1]},
      {"room_totals.csv", {"soot_mass_in_room_kg"}, &ref.soot_in_room_kg},
  };
  if (absl::Status st = ReadWants(case_dir, wants); !st.ok()) return st;
  return ref;
}

}  // namespace smoke::bench
