#include "shaders/embedded_shaders.h"

#include "shaders/embedded_shaders_internal.h"

namespace smoke::shaders {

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
