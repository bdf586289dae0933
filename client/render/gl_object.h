// GlObject: owns one GL object name (texture, framebuffer, renderbuffer, buffer, vertex array,
// program) and deletes it on destruction: RAII for every GL object of the renderer. Move-only.
// Internal to client/render. Like every GL call, creation and destruction need the owning
// context current on the calling thread; the renderer keeps it current while its objects live
// and die.
#ifndef SMOKE_CLIENT_RENDER_GL_OBJECT_H_
#define SMOKE_CLIENT_RENDER_GL_OBJECT_H_

#include <GLES3/gl31.h>

#include <utility>

namespace smoke::render {

enum class GlKind { kTexture, kFramebuffer, kRenderbuffer, kBuffer, kVertexArray, kProgram };

class GlObject {
 public:
  GlObject() = default;
  // A new object of `kind` (glGen* / glCreateProgram); id() is 0 when the driver gave none.
  static GlObject Create(GlKind kind);

  GlObject(GlObject&& other) noexcept
      : kind_(other.kind_), id_(std::exchange(other.id_, 0)) {}
  GlObject& operator=(GlObject&& other) noexcept {
    if (this != &other) {
      Reset();
      kind_ = other.kind_;
      id_ = std::exchange(other.id_, 0);
    }
    return *this;
  }
  GlObject(const GlObject&) = delete;
  GlObject& operator=(const GlObject&) = delete;
  ~GlObject() { Reset(); }

  GLuint id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }

 private:
  GlObject(GlKind kind, GLuint id) : kind_(kind), id_(id) {}
  void Reset();

  GlKind kind_ = GlKind::kTexture;
  GLuint id_ = 0;
};

}  // namespace smoke::render

#endif  // SMOKE_CLIENT_RENDER_GL_OBJECT_H_
