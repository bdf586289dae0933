#include "server/gpu/compute_program.h"

#include <GLES3/gl31.h>

#include <algorithm>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "gl/gl_status.h"
#include "shaders/embedded_shaders.h"
#include "shaders/sim/sim_bindings.h"

namespace smoke::gpu {
namespace {

// Appends `source` to `out`, replacing each `#include "file"` line by the embedded file
// `folder/file` (each file once: the bindings carry include guards, the .glsl files do not).
absl::Status Expand(absl::string_view name, absl::string_view source, absl::string_view folder,
                    std::set<std::string>* included, std::string* out) {
  for (absl::string_view line : absl::StrSplit(source, '\n')) {
    absl::string_view trimmed = absl::StripLeadingAsciiWhitespace(line);
    if (absl::ConsumePrefix(&trimmed, "#include")) {
      trimmed = absl::StripAsciiWhitespace(trimmed);
      if (trimmed.size() >= 2 && trimmed.front() == '"' && trimmed.back() == '"') {
        const std::string path = absl::StrCat(folder, "/", trimmed.substr(1, trimmed.size() - 2));
        if (!included->insert(path).second) continue;
        const std::optional<absl::string_view> file = shaders::FindEmbeddedFile(path);
        if (!file.has_value()) {
          return absl::NotFoundError(
              absl::StrCat("shader ", name, ": included file ", path, " is not embedded"));
        }
        SMOKE_GL_RETURN_IF_ERROR(Expand(name, *file, folder, included, out));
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
  log.resize(static_cast<size_t>(written));
  return log;
}

}  // namespace

absl::StatusOr<ComputeProgram> ComputeProgram::Load(absl::string_view path,
                                                    const ShaderDefines& defines) {
  const std::optional<absl::string_view> source = shaders::FindEmbeddedFile(path);
  if (!source.has_value()) {
    return absl::NotFoundError(absl::StrCat("shader ", path, ": not embedded in this binary"));
  }
  return FromSource(path, *source, defines);
}

absl::StatusOr<ComputeProgram> ComputeProgram::FromSource(absl::string_view name,
                                                          absl::string_view source,
                                                          const ShaderDefines& defines) {
  // The #version line must stay first; the variant's defines follow it.
  absl::string_view body = source;
  std::string text;
  if (absl::StartsWith(body, "#version")) {
    const size_t end = body.find('\n');
    absl::StrAppend(&text, body.substr(0, end), "\n");
    body = end == absl::string_view::npos ? absl::string_view() : body.substr(end + 1);
  }
  for (const auto& [macro, value] : defines) absl::StrAppend(&text, "#define ", macro, " ", value, "\n");
  std::set<std::string> included;
  SMOKE_GL_RETURN_IF_ERROR(Expand(name, body, "sim", &included, &text));

  ComputeProgram program;
  program.name_ = std::string(name);
  const GLuint shader = glCreateShader(GL_COMPUTE_SHADER);
  const GLchar* text_ptr = text.c_str();
  const auto text_length = static_cast<GLint>(text.size());
  glShaderSource(shader, 1, &text_ptr, &text_length);
  glCompileShader(shader);
  GLint compiled = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &compiled);
  if (compiled != GL_TRUE) {
    const std::string log = InfoLog(shader, false);
    glDeleteShader(shader);
    return absl::InternalError(absl::StrCat("shader ", name, ": compile failed: ", log));
  }
  program.id_ = glCreateProgram();
  glAttachShader(program.id_, shader);
  glLinkProgram(program.id_);
  glDeleteShader(shader);  // flagged; freed with the program
  GLint linked = GL_FALSE;
  glGetProgramiv(program.id_, GL_LINK_STATUS, &linked);
  if (linked != GL_TRUE) {
    return absl::InternalError(
        absl::StrCat("shader ", name, ": link failed: ", InfoLog(program.id_, true)));
  }
  SMOKE_GL_RETURN_IF_ERROR(gl::CheckGl(absl::StrCat("building shader ", name)));
  return program;
}

ComputeProgram& ComputeProgram::operator=(ComputeProgram&& other) noexcept {
  if (this != &other) {
    if (id_ != 0) glDeleteProgram(id_);
    id_ = other.id_;
    name_ = std::move(other.name_);
    other.id_ = 0;
  }
  return *this;
}

ComputeProgram::~ComputeProgram() {
  if (id_ != 0) glDeleteProgram(id_);
}

void ComputeProgram::Use() const { glUseProgram(id_); }

uint64_t ComputeProgram::LaunchedGroups(uint64_t invocations) {
  const uint64_t groups = (invocations + SMOKE_WORKGROUP_SIZE - 1) / SMOKE_WORKGROUP_SIZE;
  const uint64_t row = SMOKE_MAX_GROUPS_X;
  return groups <= row ? groups : (groups + row - 1) / row * row;
}

absl::Status ComputeProgram::Dispatch(uint64_t invocations) const {
  if (invocations == 0) return absl::OkStatus();
  const uint64_t groups = (invocations + SMOKE_WORKGROUP_SIZE - 1) / SMOKE_WORKGROUP_SIZE;
  const uint64_t x = std::min<uint64_t>(groups, SMOKE_MAX_GROUPS_X);
  const uint64_t y = (groups + x - 1) / x;
  if (y > SMOKE_MAX_GROUPS_X) {
    return absl::ResourceExhaustedError(
        absl::StrCat("shader ", name_, ": ", invocations, " invocations exceed one dispatch"));
  }
  glDispatchCompute(static_cast<GLuint>(x), static_cast<GLuint>(y), 1);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  return gl::CheckGl(absl::StrCat("glDispatchCompute(", name_, ")"));
}

}  // namespace smoke::gpu
