#include "server/report/csv_writer.h"

#include <cerrno>
#include <utility>

#include "absl/strings/str_cat.h"

namespace smoke::report {
namespace {

bool NeedsQuotes(const std::string& field) {
  return field.find_first_of(",\"\r\n") != std::string::npos;
}

void AppendField(const std::string& field, std::string* line) {
  if (!NeedsQuotes(field)) {
    line->append(field);
    return;
  }
  line->push_back('"');
  for (const char c : field) {
    if (c == '"') line->push_back('"');
    line->push_back(c);
  }
  line->push_back('"');
}

}  // namespace

absl::StatusOr<CsvWriter> CsvWriter::Open(const std::string& path,
                                          const std::vector<std::string>& header) {
  if (header.empty()) return absl::InvalidArgumentError(absl::StrCat(path, ": empty CSV header"));
  errno = 0;
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (file == nullptr) {
    return absl::ErrnoToStatus(errno, absl::StrCat(path, ": cannot create"));
  }
  CsvWriter writer(path, file, header.size());
  if (absl::Status status = writer.WriteLine(header); !status.ok()) return status;
  return writer;
}

absl::Status CsvWriter::WriteRow(const std::vector<std::string>& fields) {
  if (fields.size() != columns_) {
    return absl::InvalidArgumentError(absl::StrCat(path_, ": row has ", fields.size(),
                                                   " fields, the header ", columns_));
  }
  return WriteLine(fields);
}

absl::Status CsvWriter::WriteLine(const std::vector<std::string>& fields) {
  if (failed_ || file_ == nullptr) {
    return absl::FailedPreconditionError(absl::StrCat(path_, ": writer is closed or failed"));
  }
  std::string line;
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) line.push_back(',');
    AppendField(fields[i], &line);
  }
  line.push_back('\n');
  errno = 0;
  if (std::fwrite(line.data(), 1, line.size(), file_.get()) != line.size()) {
    return Fail(errno, "write failed");
  }
  return absl::OkStatus();
}

absl::Status CsvWriter::Close() {
  if (failed_ || file_ == nullptr) {
    return absl::FailedPreconditionError(absl::StrCat(path_, ": writer is closed or failed"));
  }
  errno = 0;
  const bool flushed = std::fflush(file_.get()) == 0;
  const int flush_errno = errno;
  errno = 0;
  const bool closed = std::fclose(file_.release()) == 0;
  if (!flushed) return Fail(flush_errno, "write failed");
  if (!closed) return Fail(errno, "close failed");
  return absl::OkStatus();
}

absl::Status CsvWriter::Fail(int error_number, const char* what) {
  failed_ = true;
  // A short fwrite without errno (should not happen on POSIX) still needs a non-OK status.
  if (error_number == 0) return absl::DataLossError(absl::StrCat(path_, ": ", what));
  return absl::ErrnoToStatus(error_number, absl::StrCat(path_, ": ", what));
}

}  // namespace smoke::report
