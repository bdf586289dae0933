#include "shaders/embedded_shaders.h"

#include <set>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "shaders/embedded_shaders_internal.h"

namespace smoke::shaders {
namespace {

absl::Status Expand(absl::string_view name, absl::string_view source, absl::string_view folder,
                    std::set<std::string>* included, std::string* out) {
  for (absl::string_view line : absl::StrSplit(source, '\n')) {
    absl::string_view trimmed = absl::StripLeadingAsciiWhitespace(line);
    if (absl::ConsumePrefix(&trimmed, "#include")) {
      trimmed = absl::StripAsciiWhitespace(trimmed);
      if (trimmed.size() >= 2 && trimmed.front() == '"' && trimmed.back() == '"') {
        const std::string path = absl::StrCat(folder, "/", trimmed.substr(1, trimmed.size() - 2));
        if (!included->insert(path).second) continue;
        const std::optional<absl::string_view> file = FindEmbeddedFile(path);
        if (!file.has_value()) {
          return absl::NotFoundError(
              absl::StrCat("shader ", name, ": included file ", path, " is not embedded"));
        }
        if (absl::Status st = Expand(name, *file, folder, included, out); !st.ok()) return st;
        continue;
      }
    }
    absl::StrAppend(out, line, "\n");
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::string> ShaderText(absl::string_view name, absl::string_view source,
                                       absl::string_view folder,
                                       absl::Span<const std::string> defines) {
  // The #version line must stay first; the variant's defines follow it.
  absl::string_view body = source;
  std::string text;
  if (absl::StartsWith(body, "#version")) {
    const size_t end = body.find('\n');
    absl::StrAppend(&text, body.substr(0, end), "\n");
    body = end == absl::string_view::npos ? absl::string_view() : body.substr(end + 1);
  }
  for (const std::string& define : defines) absl::StrAppend(&text, "#define ", define, "\n");
  std::set<std::string> included;
  if (absl::Status st = Expand(name, body, folder, &included, &text); !st.ok()) return st;
  return text;
}

std::optional<absl::string_view> FindEmbeddedFile(absl::string_view path) {
  for (int i = 0; i < internal::kEmbeddedFileCount; ++i) {
    const internal::EmbeddedFile& file = internal::kEmbeddedFiles[i];
    if (path == file.path) return absl::string_view(file.data, file.size);
  }
  return std::nullopt;
}

std::vector<absl::string_view> EmbeddedFilePaths() {
  std::vector<absl::string_view> paths;
  for (int i = 0; i < internal::kEmbeddedFileCount; ++i) {
    paths.push_back(internal::kEmbeddedFiles[i].path);
  }
  return paths;
}

}  // namespace smoke::shaders
