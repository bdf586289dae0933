#include "server/scenario/scenario_loader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "google/protobuf/io/tokenizer.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "google/protobuf/text_format.h"
#include "server/scenario/mesh_import.h"
#include "server/scenario/scenario_validator.h"

namespace smoke::scenario {
namespace {

// Problems TextFormat::Parser only notices after consuming the token at fault, and so reports at
// the token after it: an unknown or repeated field name at the ':' or '{' that follows it, a bad
// enum or bool value at the next field (often on the next line). These are moved back one token.
constexpr absl::string_view kReportedAfterTheirToken[] = {
    "Message type \"",                     // ... has no field named "x".
    "Unknown enumeration value of \"",     // ... for field "x".
    "Invalid value for boolean field \"",  // ... Value: "maybe".
    "Non-repeated field \"",               // ... is specified multiple times.
};
// Reported after the field's whole value: moved back to the field's name.
constexpr absl::string_view kDeprecatedField = "text format contains deprecated field \"";

bool IsReportedAfterItsToken(absl::string_view message) {
  for (absl::string_view prefix : kReportedAfterTheirToken) {
    if (absl::StartsWith(message, prefix)) return true;
  }
  // Field "y" is specified along with field "x", another member of oneof "action".
  return absl::StartsWith(message, "Field \"") &&
         absl::StrContains(message, "\" is specified along with field \"");
}

struct Position {
  int line = 0;  // 0-based, as the tokenizer counts
  int column = 0;
};

// The tokenizer in TokenBefore re-reads text the parser has already reported on.
class SilentErrorCollector final : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int /*line*/, google::protobuf::io::ColumnNumber /*column*/,
                const std::string& /*message*/) override {}
};

// The start of the last token of `text` that starts before `position` (tokenized as
// TextFormat::Parser does) and, when `wanted` is not empty, reads `wanted`; `position` itself
// when there is none.
Position TokenBefore(absl::string_view text, Position position, absl::string_view wanted) {
  google::protobuf::io::ArrayInputStream input(text.data(), static_cast<int>(text.size()));
  SilentErrorCollector silent;
  google::protobuf::io::Tokenizer tokenizer(&input, &silent);
  tokenizer.set_allow_f_after_float(true);
  tokenizer.set_comment_style(google::protobuf::io::Tokenizer::SH_COMMENT_STYLE);
  Position found = position;
  while (tokenizer.Next()) {
    const google::protobuf::io::Tokenizer::Token& token = tokenizer.current();
    if (token.line > position.line ||
        (token.line == position.line && token.column >= position.column)) {
      break;
    }
    if (wanted.empty() || token.text == wanted) found = {token.line, token.column};
  }
  return found;
}

// Where the token at fault starts, given where the parser reported `message`.
Position FaultPosition(absl::string_view text, Position reported, absl::string_view message) {
  if (IsReportedAfterItsToken(message)) return TokenBefore(text, reported, "");
  if (absl::StartsWith(message, kDeprecatedField)) {
    absl::string_view name = message.substr(kDeprecatedField.size());
    name = name.substr(0, name.find('"'));
    return TokenBefore(text, reported, name);
  }
  return reported;
}

// Collects the parser's errors and warnings as "<source>:<line>:<col>: <message>", 1-based, at
// the token at fault.
class LocatedErrorCollector final : public google::protobuf::io::ErrorCollector {
 public:
  LocatedErrorCollector(absl::string_view text, absl::string_view source_name)
      : text_(text), source_name_(source_name) {}

  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    problems_.push_back(Format(line, column, message, ""));
  }
  void AddWarning(int line, google::protobuf::io::ColumnNumber column,
                  const std::string& message) override {
    problems_.push_back(Format(line, column, message, "warning: "));
  }

  bool empty() const { return problems_.empty(); }
  std::string Joined() const { return absl::StrJoin(problems_, "; "); }

 private:
  std::string Format(int line, int column, absl::string_view message,
                     absl::string_view kind) const {
    // The parser reports a negative line for problems that have no position.
    if (line < 0) return absl::StrCat(source_name_, ": ", kind, message);
    const Position at = FaultPosition(text_, {line, column}, message);
    return absl::StrCat(source_name_, ":", at.line + 1, ":", at.column + 1, ": ", kind, message);
  }

  absl::string_view text_;
  absl::string_view source_name_;
  std::vector<std::string> problems_;
};

// Closes a file descriptor on scope exit.
class ScopedFd {
 public:
  explicit ScopedFd(int fd) : fd_(fd) {}
  ScopedFd(const ScopedFd&) = delete;
  ScopedFd& operator=(const ScopedFd&) = delete;
  ~ScopedFd() {
    if (fd_ >= 0) close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

absl::Status TooLarge(absl::string_view what, int64_t bytes, int64_t max_bytes) {
  return absl::ResourceExhaustedError(
      absl::StrCat(what, ": ", bytes, " bytes exceeds the limit of ", max_bytes, " bytes"));
}

// The same code with "<prefix>: " in front of the message.
absl::Status Prefixed(absl::string_view prefix, const absl::Status& status) {
  return absl::Status(status.code(), absl::StrCat(prefix, ": ", status.message()));
}

// The folder of a file's path, for the paths inside it: "." for a bare name.
std::string FolderOf(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

absl::StatusOr<std::string> ReadRegularFile(const std::string& path, int64_t max_bytes) {
  // O_NONBLOCK: opening a FIFO must not hang; it is rejected below as not a regular file.
  ScopedFd fd(open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
  if (fd.get() < 0) return absl::ErrnoToStatus(errno, absl::StrCat(path, ": cannot open"));
  struct stat info {};
  if (fstat(fd.get(), &info) != 0) {
    return absl::ErrnoToStatus(errno, absl::StrCat(path, ": cannot stat"));
  }
  if (!S_ISREG(info.st_mode)) {
    return absl::FailedPreconditionError(absl::StrCat(path, ": not a regular file"));
  }
  if (info.st_size > max_bytes) return TooLarge(path, info.st_size, max_bytes);

  // Read until end of file rather than trusting st_size, but never past the cap (the file may
  // grow while we read it).
  std::string contents;
  contents.resize(static_cast<size_t>(info.st_size) + 1);
  size_t used = 0;
  while (true) {
    if (used == contents.size()) {
      if (static_cast<int64_t>(used) > max_bytes) {
        return TooLarge(path, static_cast<int64_t>(used), max_bytes);
      }
      contents.resize(std::min(contents.size() * 2, static_cast<size_t>(max_bytes) + 1));
    }
    const ssize_t n = read(fd.get(), contents.data() + used, contents.size() - used);
    if (n < 0) {
      if (errno == EINTR) continue;
      return absl::ErrnoToStatus(errno, absl::StrCat(path, ": cannot read"));
    }
    if (n == 0) break;
    used += static_cast<size_t>(n);
  }
  if (static_cast<int64_t>(used) > max_bytes) {
    return TooLarge(path, static_cast<int64_t>(used), max_bytes);
  }
  contents.resize(used);
  return contents;
}

absl::Status ParseTextMessage(absl::string_view text, absl::string_view source_name,
                              google::protobuf::Message* message) {
  if (static_cast<int64_t>(text.size()) > kMaxScenarioFileBytes) {
    return TooLarge(source_name, static_cast<int64_t>(text.size()), kMaxScenarioFileBytes);
  }
  message->Clear();
  LocatedErrorCollector collector(text, source_name);
  google::protobuf::TextFormat::Parser parser;
  parser.RecordErrorsTo(&collector);
  parser.AllowUnknownField(false);
  parser.AllowUnknownExtension(false);
  google::protobuf::io::ArrayInputStream input(text.data(), static_cast<int>(text.size()));
  const bool parsed = parser.Parse(&input, message);
  if (parsed && collector.empty()) return absl::OkStatus();
  if (collector.empty()) {
    // Not expected: the parser reports every failure it returns. Keep the source anyway.
    return absl::InvalidArgumentError(absl::StrCat(source_name, ": not valid text format"));
  }
  return absl::InvalidArgumentError(collector.Joined());
}

absl::StatusOr<smoke::v1::Scenario> ParseScenarioText(absl::string_view text,
                                                      absl::string_view source_name) {
  smoke::v1::Scenario scenario;
  if (absl::Status st = ParseTextMessage(text, source_name, &scenario); !st.ok()) return st;
  return scenario;
}

absl::StatusOr<smoke::v1::Scenario> LoadScenarioFile(const std::string& path) {
  return LoadScenarioFile(path, nullptr);
}

absl::StatusOr<smoke::v1::Scenario> LoadScenarioFile(const std::string& path,
                                                     MeshImportReport* report) {
  absl::StatusOr<std::string> text = ReadRegularFile(path, kMaxScenarioFileBytes);
  if (!text.ok()) return text.status();
  absl::StatusOr<smoke::v1::Scenario> scenario = ParseScenarioText(*text, path);
  if (!scenario.ok()) return scenario.status();
  absl::StatusOr<MeshImportReport> mesh = ResolveMesh(scenario->mutable_room(), FolderOf(path));
  if (!mesh.ok()) return Prefixed(path, mesh.status());
  if (absl::Status st = ValidateScenario(*scenario); !st.ok()) return Prefixed(path, st);
  if (report != nullptr) *report = *std::move(mesh);
  return scenario;
}

}  // namespace smoke::scenario
