// Embedded shaders: the files under shaders/ as compiled into the binary at build time, so that
// no shader is read from disk at run time (no cwd-relative paths). Paths are relative to shaders/
// with '/' separators: "sim/particle_update.comp", "sim/sim_bindings.h".
//
// The data is static and immutable: the views returned live for the whole program, and every
// function may be called from any thread.
#ifndef SMOKE_SHADERS_EMBEDDED_SHADERS_H_
#define SMOKE_SHADERS_EMBEDDED_SHADERS_H_

#include <optional>
#include <vector>

#include "absl/strings/string_view.h"

namespace smoke::shaders {

// The contents of an embedded file, or nullopt when no file has that path.
std::optional<absl::string_view> FindEmbeddedFile(absl::string_view path);

// Every embedded path, in build order.
std::vector<absl::string_view> EmbeddedFilePaths();

}  // namespace smoke::shaders

#endif  // SMOKE_SHADERS_EMBEDDED_SHADERS_H_
