// The table the build generates from the shader files (shaders/cmake/embed_files.cmake); read it
// through embedded_shaders.h.
#ifndef SMOKE_SHADERS_EMBEDDED_SHADERS_INTERNAL_H_
#define SMOKE_SHADERS_EMBEDDED_SHADERS_INTERNAL_H_

#include <cstddef>

namespace smoke::shaders::internal {

struct EmbeddedFile {
  const char* path;  // relative to shaders/, for example "sim/particle_update.comp"
  const char* data;  // `size` bytes, then a NUL
  size_t size;
};

extern const EmbeddedFile kEmbeddedFiles[];
extern const int kEmbeddedFileCount;

}  // namespace smoke::shaders::internal

#endif  // SMOKE_SHADERS_EMBEDDED_SHADERS_INTERNAL_H_
