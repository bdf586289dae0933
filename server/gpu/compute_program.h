// ComputeProgram: one linked GLSL ES compute program (RAII), built from an embedded shader file
// (shaders/embedded_shaders.h). Loading resolves `#include "name"` lines against the embedded
// files of the shader's folder (each file once) and inserts the variant's `#define`s after the
// `#version` line, so one shader file serves every variant.
//
//   absl::StatusOr<ComputeProgram> update =
//       ComputeProgram::Load("sim/particle_update.comp", {{"SMOKE_SAMPLE_COUNT", "26"}});
//   update->Use();
//   RETURN_IF_ERROR(update->Dispatch(particles));
//
// Errors: NotFound when the shader or an included file is not embedded (naming it); Internal
// when compiling or linking fails, with the shader's name and the driver's info log. Needs a
// current context for every call, the destructor included. Move-only.
#ifndef SMOKE_SERVER_GPU_COMPUTE_PROGRAM_H_
#define SMOKE_SERVER_GPU_COMPUTE_PROGRAM_H_

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace smoke::gpu {

using ShaderDefines = std::vector<std::pair<std::string, std::string>>;

class ComputeProgram {
 public:
  ComputeProgram() = default;
  static absl::StatusOr<ComputeProgram> Load(absl::string_view path,
                                             const ShaderDefines& defines = {});
  // Compiles `source` (includes resolved against the embedded files under sim/) as the shader
  // called `name` in errors.
  static absl::StatusOr<ComputeProgram> FromSource(absl::string_view name,
                                                   absl::string_view source,
                                                   const ShaderDefines& defines = {});

  ComputeProgram(ComputeProgram&& other) noexcept { *this = static_cast<ComputeProgram&&>(other); }
  ComputeProgram& operator=(ComputeProgram&& other) noexcept;
  ComputeProgram(const ComputeProgram&) = delete;
  ComputeProgram& operator=(const ComputeProgram&) = delete;
  ~ComputeProgram();

  const std::string& name() const { return name_; }

  // Makes this the current program.
  void Use() const;
  // Runs the current program over `invocations` invocations, in workgroups of
  // SMOKE_WORKGROUP_SIZE laid out in rows of SMOKE_MAX_GROUPS_X (see sim_common.glsl), followed
  // by a storage barrier. Nothing is dispatched for 0.
  absl::Status Dispatch(uint64_t invocations) const;

  // Workgroups a dispatch of `invocations` launches, rows included (the extra ones of the last
  // row run too, and must find nothing to do).
  static uint64_t LaunchedGroups(uint64_t invocations);

 private:
  uint32_t id_ = 0;
  std::string name_;
};

}  // namespace smoke::gpu

#endif  // SMOKE_SERVER_GPU_COMPUTE_PROGRAM_H_
