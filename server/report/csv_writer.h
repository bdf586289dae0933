// CsvWriter: writes one CSV file (RFC 4180: comma-separated, "\n" line ends, fields that hold a
// comma, a quote or a line break quoted with doubled quotes), header first.
//
//   absl::StatusOr<CsvWriter> csv = CsvWriter::Open("out/layer.csv", {"time_s", "particles"});
//   if (!csv.ok()) return csv.status();
//   RETURN_IF_ERROR(csv->WriteRow({"0", "0"}));
//   return csv->Close();  // reports a failed final flush (a full disk shows up here)
//
// Errors name the path and the errno text; their code follows errno (absl::ErrnoToStatus:
// NotFound for a missing directory, PermissionDenied, ResourceExhausted for a full disk, ...).
// A row whose width differs from the header's is InvalidArgument and writes nothing (the writer
// stays usable). After an I/O error the writer is failed: later calls return FailedPrecondition.
//
// The writer owns its FILE; destruction closes it and drops any error, so call Close() where the
// result matters. Movable, not copyable, not thread-safe.
#ifndef SMOKE_SERVER_REPORT_CSV_WRITER_H_
#define SMOKE_SERVER_REPORT_CSV_WRITER_H_

#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace smoke::report {

class CsvWriter {
 public:
  // Creates (or truncates) `path` and writes the header row.
  static absl::StatusOr<CsvWriter> Open(const std::string& path,
                                        const std::vector<std::string>& header);

  CsvWriter(CsvWriter&&) = default;
  CsvWriter& operator=(CsvWriter&&) = default;
  ~CsvWriter() = default;

  // Writes one row; `fields` must have as many entries as the header.
  absl::Status WriteRow(const std::vector<std::string>& fields);

  // Flushes and closes the file. Calling it again, or writing afterwards, is FailedPrecondition.
  absl::Status Close();

  const std::string& path() const { return path_; }

 private:
  struct FileCloser {
    void operator()(std::FILE* file) const { std::fclose(file); }
  };

  CsvWriter(std::string path, std::FILE* file, size_t columns)
      : path_(std::move(path)), file_(file), columns_(columns) {}
  absl::Status WriteLine(const std::vector<std::string>& fields);
  absl::Status Fail(int error_number, const char* what);

  std::string path_;
  std::unique_ptr<std::FILE, FileCloser> file_;
  size_t columns_ = 0;
  bool failed_ = false;
};

}  // namespace smoke::report

#endif  // SMOKE_SERVER_REPORT_CSV_WRITER_H_
