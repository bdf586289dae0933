// Embedded shaders: the files under shaders/ as compiled into the binary at build time, so that
// no shader is read from disk at run time (no cwd-relative paths). Paths are relative to shaders/
// with '/' separators: "sim/particle_update.comp", "sim/sim_bindings.h".
//
// The data is static and immutable: the views returned live for the whole program, and every
// function may be called from any thread.
//
// ShaderText prepares an embedded shader for glShaderSource, the one preprocessing both the GPU
// solver's compute kernels and the renderer's stages share (GLSL ES has no #include).
#ifndef SMOKE_SHADERS_EMBEDDED_SHADERS_H_
#define SMOKE_SHADERS_EMBEDDED_SHADERS_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"

namespace smoke::shaders {

// The contents of an embedded file, or nullopt when no file has that path.
std::optional<absl::string_view> FindEmbeddedFile(absl::string_view path);

// Every embedded path, in build order.
std::vector<absl::string_view> EmbeddedFilePaths();

// The text of `source` (the embedded file `name`, e.g. "sim/emit.comp") ready to compile: its
// #version line first, then "#define <d>" for each of `defines` ("NAME" or "NAME VALUE"), then
// the body with every `#include "file"` line replaced by the embedded file `folder/file`, each
// file once (the bindings headers carry include guards, the .glsl files do not). NotFound
// names an included file that is not embedded.
absl::StatusOr<std::string> ShaderText(absl::string_view name, absl::string_view source,
                                       absl::string_view folder,
                                       absl::Span<const std::string> defines);

}  // namespace smoke::shaders

#endif  // SMOKE_SHADERS_EMBEDDED_SHADERS_H_
