// The validation matrix (bench/fidelity/matrix.csv): the cases bench_fidelity scores and
// bench_pareto sweeps, each marked train or test before any calibration. One line per case:
//
//   case,split,reference,scenario,duration_s
//
// `reference` is the FDS case folder: "shared/X" is X under the shared reference folder
// (../shared/reference/fds), any other path is relative to the repository root, as `scenario`
// is. Lines starting with '#' are comments; the first other line is the header.
//
//   absl::StatusOr<std::vector<MatrixCase>> m = ReadMatrix(path, reference_dir, repo_dir);
//   absl::StatusOr<MatrixCase> door = FindCase(*m, "door");
//
// Pure functions over the file; thread-safe.
#ifndef SMOKE_BENCH_FIDELITY_VALIDATION_MATRIX_H_
#define SMOKE_BENCH_FIDELITY_VALIDATION_MATRIX_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace smoke::bench {

struct MatrixCase {
  std::string name;
  std::string split;          // "train" or "test"
  std::string reference_dir;  // resolved
  std::string scenario_path;  // resolved
  double duration_s = 180.0;  // what FDS ran
};

// Errors: NotFound for a file that does not open; InvalidArgument with "path:line:" for a line
// that is not case,train|test,reference,scenario,duration_s > 0.
absl::StatusOr<std::vector<MatrixCase>> ReadMatrix(const std::string& path,
                                                   const std::string& reference_dir,
                                                   const std::string& repo_dir);

// The case named `name`; NotFound when the matrix has none.
absl::StatusOr<MatrixCase> FindCase(const std::vector<MatrixCase>& matrix, absl::string_view name);

}  // namespace smoke::bench

#endif  // SMOKE_BENCH_FIDELITY_VALIDATION_MATRIX_H_
