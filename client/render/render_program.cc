#include "client/render/render_program.h"

#include <algorithm>
#include <optional>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "gl/gl_status.h"
#include "shaders/embedded_shaders.h"

namespace smoke::render {
namespace {

constexpr absl::string_view kFolder = "render";

// Appends `source` to `out`, replacing each `#include "file"` line by the embedded file
// `render/file` (each file once: the bindings carry include guards, the .glsl files do not).
absl::Status Expand(absl::string_view name, absl::string_view source,
                    std::set<std::string>* included, std::string* out) {
  for (absl::string_view line : absl::StrSplit(source, '\n')) {
    absl::string_view trimmed = absl::StripLeadingAsciiWhitespace(line);
    if (absl::ConsumePrefix(&trimmed, "#include")) {
      trimmed = absl::StripAsciiWhitespace(trimmed);
      if (trimmed.size() >= 2 && trimmed.front() == '"' && trimmed.back() == '"') {
        const std::string path = absl::StrCat(kFolder, "/", trimmed.substr(1, trimmed.size() - 2));
        if (!included->insert(path).second) continue;
        const std::optional<absl::string_view> file = shaders::FindEmbeddedFile(path);
        if (!file.has_value()) {
          return absl::NotFoundError(
              absl::StrCat("shader ", name, ": included file ", path, " is not embedded"));
        }
        SMOKE_GL_RETURN_IF_ERROR(Expand(name, *file, included, out));
        continue;
      }
    }
    absl::StrAppend(out, line, "\n");
  }
  return absl::OkStatus();
}

std::string InfoLog(GLuint object, bool is_program) {
  GLint length = 0;
  if (is_program) {
    glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
  } else {
    glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
  }
  std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
  GLsizei written = 0;
  if (is_program) {
    glGetProgramInfoLog(object, static_cast<GLsizei>(log.size()), &written, log.data());
  } else {
    glGetShaderInfoLog(object, static_cast<GLsizei>(log.size()), &written, log.data());
  }
  log.resize(static_cast<size_t>(std::max(written, 0)));
  return log;
}

// Expands `path` with `defines` and compiles it; the caller deletes the shader.
absl::StatusOr<GLuint> Compile(GLenum stage, absl::string_view path,
                               const std::vector<std::string>& defines) {
  const std::optional<absl::string_view> source = shaders::FindEmbeddedFile(path);
  if (!source.has_value()) {
    return absl::NotFoundError(absl::StrCat("shader ", path, ": not embedded in this binary"));
  }
  // The #version line must stay first; the variant's defines follow it.
  absl::string_view body = *source;
  std::string text;
  if (absl::StartsWith(body, "#version")) {
    const size_t end = body.find('\n');
    absl::StrAppend(&text, body.substr(0, end), "\n");
    body = end == absl::string_view::npos ? absl::string_view() : body.substr(end + 1);
  }
  for (const std::string& macro : defines) absl::StrAppend(&text, "#define ", macro, "\n");
  std::set<std::string> included;
  SMOKE_GL_RETURN_IF_ERROR(Expand(path, body, &included, &text));

  const GLuint shader = glCreateShader(stage);
  if (shader == 0) {
    SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl(absl::StrCat("glCreateShader(", path, ")")));
    return absl::InternalError(absl::StrCat("shader ", path, ": glCreateShader failed"));
  }
  const GLchar* text_ptr = text.c_str();
  const auto text_length = static_cast<GLint>(text.size());
  glShaderSource(shader, 1, &text_ptr, &text_length);
  glCompileShader(shader);
  GLint compiled = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &compiled);
  if (compiled != GL_TRUE) {
    const std::string log = InfoLog(shader, false);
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
                                            InfoLog(program.id(), true)));
  }
  SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl(absl::StrCat("building shader ", program.name_)));
  return program;
}

}  // namespace smoke::render
