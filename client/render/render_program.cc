#include "client/render/render_program.h"

#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gl/gl_status.h"
#include "shaders/embedded_shaders.h"

namespace smoke::render {
namespace {

constexpr absl::string_view kFolder = "render";

// Expands `path` with `defines` and compiles it; the caller deletes the shader.
absl::StatusOr<GLuint> Compile(GLenum stage, absl::string_view path,
                               const std::vector<std::string>& defines) {
  const std::optional<absl::string_view> source = shaders::FindEmbeddedFile(path);
  if (!source.has_value()) {
    return absl::NotFoundError(absl::StrCat("shader ", path, ": not embedded in this binary"));
  }
  absl::StatusOr<std::string> text = shaders::ShaderText(path, *source, kFolder, defines);
  if (!text.ok()) return text.status();

  const GLuint shader = glCreateShader(stage);
  if (shader == 0) {
    SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl(absl::StrCat("glCreateShader(", path, ")")));
    return absl::InternalError(absl::StrCat("shader ", path, ": glCreateShader failed"));
  }
  const GLchar* text_ptr = text->c_str();
  const auto text_length = static_cast<GLint>(text->size());
  glShaderSource(shader, 1, &text_ptr, &text_length);
  glCompileShader(shader);
  GLint compiled = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &compiled);
  if (compiled != GL_TRUE) {
    const std::string log = gl::GlInfoLog(shader, false);
    glDeleteShader(shader);
    return absl::InternalError(absl::StrCat("shader ", path, ": compile failed: ", log));
  }
  return shader;
}

}  // namespace

absl::StatusOr<RenderProgram> RenderProgram::Load(absl::string_view vertex_path,
                                                  absl::string_view fragment_path,
                                                  const std::vector<std::string>& defines) {
  RenderProgram program;
  program.name_ = absl::StrCat(vertex_path, " + ", fragment_path);
  absl::StatusOr<GLuint> vertex = Compile(GL_VERTEX_SHADER, vertex_path, defines);
  if (!vertex.ok()) return vertex.status();
  absl::StatusOr<GLuint> fragment = Compile(GL_FRAGMENT_SHADER, fragment_path, defines);
  if (!fragment.ok()) {
    glDeleteShader(*vertex);
    return fragment.status();
  }
  program.program_ = GlObject::Create(GlKind::kProgram);
  glAttachShader(program.id(), *vertex);
  glAttachShader(program.id(), *fragment);
  glLinkProgram(program.id());
  glDeleteShader(*vertex);  // flagged; freed with the program
  glDeleteShader(*fragment);
  GLint linked = GL_FALSE;
  glGetProgramiv(program.id(), GL_LINK_STATUS, &linked);
  if (linked != GL_TRUE) {
    return absl::InternalError(absl::StrCat("shader ", program.name_, ": link failed: ",
                                            gl::GlInfoLog(program.id(), true)));
  }
  SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl(absl::StrCat("building shader ", program.name_)));
  return program;
}

}  // namespace smoke::render
