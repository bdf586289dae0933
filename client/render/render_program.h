// RenderProgram: one linked GLSL ES vertex + fragment program (RAII), built from embedded shader
// files under shaders/render/ (shaders/embedded_shaders.h). Loading resolves
// `#include "name"` lines against the embedded files of render/ (each file once) and inserts the
// variant's `#define`s after the `#version` line, so one file serves every variant. Internal to
// client/render.
//
//   absl::StatusOr<RenderProgram> depth_only = RenderProgram::Load(
//       "render/particle.vert", "render/particle.frag", {"SMOKE_PARTICLE_DEPTH_ONLY"});
//   glUseProgram(depth_only->id());
//
// Errors: NotFound when a shader or an included file is not embedded (naming it); Internal when
// compiling or linking fails, with the shader's name and the driver's info log. Needs the owning
// context current for every call, destruction included. Move-only.
#ifndef SMOKE_CLIENT_RENDER_RENDER_PROGRAM_H_
#define SMOKE_CLIENT_RENDER_RENDER_PROGRAM_H_

#include <GLES3/gl31.h>

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "client/render/gl_object.h"

namespace smoke::render {

class RenderProgram {
 public:
  // `defines`: macro names defined (empty) in both stages.
  static absl::StatusOr<RenderProgram> Load(absl::string_view vertex_path,
                                            absl::string_view fragment_path,
                                            const std::vector<std::string>& defines = {});

  GLuint id() const { return program_.id(); }
  const std::string& name() const { return name_; }

 private:
  GlObject program_;
  std::string name_;
};

}  // namespace smoke::render

#endif  // SMOKE_CLIENT_RENDER_RENDER_PROGRAM_H_
