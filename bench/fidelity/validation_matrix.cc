#include "bench/fidelity/validation_matrix.h"

#include <algorithm>
#include <fstream>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace smoke::bench {

absl::StatusOr<std::vector<MatrixCase>> ReadMatrix(const std::string& path,
                                                   const std::string& reference_dir,
                                                   const std::string& repo_dir) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  std::vector<MatrixCase> cases;
  std::string line;
  bool header = true;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> cells = absl::StrSplit(line, ',');
    if (header) {
      header = false;
      continue;
    }
    MatrixCase c;
    if (cells.size() != 5 || !absl::SimpleAtod(cells[4], &c.duration_s) || !(c.duration_s > 0.0) ||
        (cells[1] != "train" && cells[1] != "test")) {
      return absl::InvalidArgumentError(absl::StrCat(
          path, ":", line_no, ": want case,train|test,reference,scenario,duration_s > 0"));
    }
    c.name = cells[0];
    c.split = cells[1];
    constexpr absl::string_view kShared = "shared/";
    c.reference_dir = absl::StartsWith(cells[2], kShared)
                          ? absl::StrCat(reference_dir, "/", cells[2].substr(kShared.size()))
                          : absl::StrCat(repo_dir, "/", cells[2]);
    c.scenario_path = absl::StrCat(repo_dir, "/", cells[3]);
    cases.push_back(std::move(c));
  }
  return cases;
}

absl::StatusOr<MatrixCase> FindCase(const std::vector<MatrixCase>& matrix, absl::string_view name) {
  const auto it = std::find_if(matrix.begin(), matrix.end(),
                               [&](const MatrixCase& c) { return c.name == name; });
  if (it == matrix.end()) {
    return absl::NotFoundError(absl::StrCat("no case \"", name, "\" in the matrix"));
  }
  return *it;
}

}  // namespace smoke::bench
