#include "bench/fidelity/fds_reference.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <utility>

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

absl::StatusOr<FdsReference> FdsReference::Load(const std::string& case_dir) {
  FdsReference ref;
  ref.name = case_dir;
  struct Want {
    const char* file;
    std::vector<std::string> columns;
    Series* out;
    bool optional = false;  // absent: the series stays empty
  };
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
  for (const Want& want : wants) {
    const std::string path = absl::StrCat(case_dir, "/", want.file);
    absl::StatusOr<NumericCsv> csv = NumericCsv::Read(path);
    if (!csv.ok()) return csv.status();
    if (want.optional && !csv->Column(want.columns.front()).ok()) continue;
    absl::StatusOr<Series> s = SeriesOf(*csv, path, want.columns);
    if (!s.ok()) return s.status();
    *want.out = *std::move(s);
  }
  return ref;
}

}  // namespace smoke::bench
