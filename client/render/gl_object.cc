#include "client/render/gl_object.h"

namespace smoke::render {

GlObject GlObject::Create(GlKind kind) {
  GLuint id = 0;
  switch (kind) {
    case GlKind::kTexture: glGenTextures(1, &id); break;
    case GlKind::kFramebuffer: glGenFramebuffers(1, &id); break;
    case GlKind::kRenderbuffer: glGenRenderbuffers(1, &id); break;
    case GlKind::kBuffer: glGenBuffers(1, &id); break;
    case GlKind::kVertexArray: glGenVertexArrays(1, &id); break;
    case GlKind::kProgram: id = glCreateProgram(); break;
  }
  return GlObject(kind, id);
}

void GlObject::Reset() {
  if (id_ == 0) return;
  switch (kind_) {
    case GlKind::kTexture: glDeleteTextures(1, &id_); break;
    case GlKind::kFramebuffer: glDeleteFramebuffers(1, &id_); break;
    case GlKind::kRenderbuffer: glDeleteRenderbuffers(1, &id_); break;
    case GlKind::kBuffer: glDeleteBuffers(1, &id_); break;
    case GlKind::kVertexArray: glDeleteVertexArrays(1, &id_); break;
    case GlKind::kProgram: glDeleteProgram(id_); break;
  }
  id_ = 0;
}

}  // namespace smoke::render
