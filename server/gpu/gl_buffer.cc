#include "server/gpu/gl_buffer.h"

#include <GLES3/gl31.h>

#include <algorithm>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "gl/gl_status.h"

namespace smoke::gpu {

absl::StatusOr<GlBuffer> GlBuffer::Create(size_t bytes, const void* data) {
  GlBuffer buffer;
  buffer.bytes_ = std::max<size_t>(bytes, 4);
  glGenBuffers(1, &buffer.id_);
  glBindBuffer(GL_SHADER_STORAGE_BUFFER, buffer.id_);
  glBufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(buffer.bytes_),
               bytes >= buffer.bytes_ ? data : nullptr, GL_DYNAMIC_DRAW);
  SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl(absl::StrCat("glBufferData(", buffer.bytes_, " bytes)")));
  return buffer;
}

GlBuffer& GlBuffer::operator=(GlBuffer&& other) noexcept {
  if (this != &other) {
    if (id_ != 0) glDeleteBuffers(1, &id_);
    id_ = other.id_;
    bytes_ = other.bytes_;
    other.id_ = 0;
    other.bytes_ = 0;
  }
  return *this;
}

GlBuffer::~GlBuffer() {
  if (id_ != 0) glDeleteBuffers(1, &id_);
}

void GlBuffer::BindStorage(int binding) const {
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, static_cast<GLuint>(binding), id_);
}

void GlBuffer::BindUniform(int binding) const {
  glBindBufferBase(GL_UNIFORM_BUFFER, static_cast<GLuint>(binding), id_);
}

absl::Status GlBuffer::Write(size_t offset, const void* data, size_t bytes) const {
  if (bytes == 0) return absl::OkStatus();
  if (offset + bytes > bytes_) {
    return absl::InvalidArgumentError(
        absl::StrCat("buffer write of ", bytes, " bytes at ", offset, " past its ", bytes_));
  }
  glBindBuffer(GL_COPY_WRITE_BUFFER, id_);
  glBufferSubData(GL_COPY_WRITE_BUFFER, static_cast<GLintptr>(offset),
                  static_cast<GLsizeiptr>(bytes), data);
  return gl::CheckGl("glBufferSubData");
}

absl::Status GlBuffer::Read(size_t offset, size_t bytes, void* out) const {
  if (bytes == 0) return absl::OkStatus();
  if (offset + bytes > bytes_) {
    return absl::InvalidArgumentError(
        absl::StrCat("buffer read of ", bytes, " bytes at ", offset, " past its ", bytes_));
  }
  // Shader writes reach buffer reads through the mapping only after this barrier.
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  glBindBuffer(GL_COPY_READ_BUFFER, id_);
  void* mapped = glMapBufferRange(GL_COPY_READ_BUFFER, static_cast<GLintptr>(offset),
                                  static_cast<GLsizeiptr>(bytes), GL_MAP_READ_BIT);
  if (mapped == nullptr) {
    absl::Status st = gl::CheckGl("glMapBufferRange(read)");
    return st.ok() ? absl::InternalError("glMapBufferRange(read) returned null") : st;
  }
  std::memcpy(out, mapped, bytes);
  if (!glUnmapBuffer(GL_COPY_READ_BUFFER)) {
    return absl::UnavailableError("glUnmapBuffer: buffer contents lost");
  }
  return gl::CheckGl("reading a buffer");
}

absl::Status GlBuffer::CopyFrom(const GlBuffer& source, size_t bytes) const {
  if (bytes == 0) return absl::OkStatus();
  if (bytes > bytes_ || bytes > source.bytes_) {
    return absl::InvalidArgumentError(absl::StrCat("buffer copy of ", bytes, " bytes past ",
                                                   source.bytes_, " or ", bytes_));
  }
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  glBindBuffer(GL_COPY_READ_BUFFER, source.id_);
  glBindBuffer(GL_COPY_WRITE_BUFFER, id_);
  glCopyBufferSubData(GL_COPY_READ_BUFFER, GL_COPY_WRITE_BUFFER, 0, 0,
                      static_cast<GLsizeiptr>(bytes));
  return gl::CheckGl("glCopyBufferSubData");
}

}  // namespace smoke::gpu
