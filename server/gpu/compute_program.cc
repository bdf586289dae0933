#include "server/gpu/compute_program.h"

#include <GLES3/gl31.h>

#include <algorithm>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gl/gl_status.h"
#include "shaders/embedded_shaders.h"
#include "shaders/sim/sim_bindings.h"

namespace smoke::gpu {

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
  std::vector<std::string> define_lines;
  for (const auto& [macro, value] : defines) define_lines.push_back(absl::StrCat(macro, " ", value));
  absl::StatusOr<std::string> text = shaders::ShaderText(name, source, "sim", define_lines);
  if (!text.ok()) return text.status();

  ComputeProgram program;
  program.name_ = std::string(name);
  const GLuint shader = glCreateShader(GL_COMPUTE_SHADER);
  const GLchar* text_ptr = text->c_str();
  const auto text_length = static_cast<GLint>(text->size());
  glShaderSource(shader, 1, &text_ptr, &text_length);
  glCompileShader(shader);
  GLint compiled = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &compiled);
  if (compiled != GL_TRUE) {
    const std::string log = gl::GlInfoLog(shader, false);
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
        absl::StrCat("shader ", name, ": link failed: ", gl::GlInfoLog(program.id_, true)));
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
