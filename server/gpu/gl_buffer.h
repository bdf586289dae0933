// GlBuffer: an owned GL buffer object (RAII), sized in bytes. Needs a current context for every
// call, the destructor included; move-only.
//
//   absl::StatusOr<GlBuffer> grid = GlBuffer::Create(cells * sizeof(uint32_t));
//   grid->BindBase(SMOKE_SSBO_GRID);
//
// Errors name the GL error (gl_status.h): ResourceExhausted when the driver is out of memory.
#ifndef SMOKE_SERVER_GPU_GL_BUFFER_H_
#define SMOKE_SERVER_GPU_GL_BUFFER_H_

#include <cstddef>
#include <cstdint>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace smoke::gpu {

class GlBuffer {
 public:
  GlBuffer() = default;
  // A buffer of `bytes` bytes (at least 4, so that an empty one can still be bound), contents
  // undefined unless `data` is given.
  static absl::StatusOr<GlBuffer> Create(size_t bytes, const void* data = nullptr);

  GlBuffer(GlBuffer&& other) noexcept { *this = static_cast<GlBuffer&&>(other); }
  GlBuffer& operator=(GlBuffer&& other) noexcept;
  GlBuffer(const GlBuffer&) = delete;
  GlBuffer& operator=(const GlBuffer&) = delete;
  ~GlBuffer();

  uint32_t id() const { return id_; }
  size_t bytes() const { return bytes_; }

  // Binds the buffer to shader storage binding `binding`.
  void BindStorage(int binding) const;
  // Binds the buffer to uniform binding `binding`.
  void BindUniform(int binding) const;
  // Writes `bytes` bytes at `offset`. InvalidArgument past the end.
  absl::Status Write(size_t offset, const void* data, size_t bytes) const;
  // Reads `bytes` bytes at `offset` into `out` (waits for the GPU). InvalidArgument past the end.
  absl::Status Read(size_t offset, size_t bytes, void* out) const;
  // Copies `bytes` bytes from `source` at offset 0 to this buffer at offset 0.
  absl::Status CopyFrom(const GlBuffer& source, size_t bytes) const;

 private:
  uint32_t id_ = 0;
  size_t bytes_ = 0;
};

}  // namespace smoke::gpu

#endif  // SMOKE_SERVER_GPU_GL_BUFFER_H_
