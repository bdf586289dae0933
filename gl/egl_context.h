// EglContext: a headless OpenGL ES 3.1 context, with no window and no display server, shared by
// the GPU solver (server/gpu, compute shaders) and the client's renderer (client/render, which
// draws into framebuffer objects: the context is surfaceless, so there is no default
// framebuffer). Platforms, in the order kAuto tries them:
//   1. EGL_EXT_platform_device: the EGL devices of the machine (NVIDIA's driver offers its GPUs
//      here), hardware devices first;
//   2. Mesa's surfaceless platform (EGL_MESA_platform_surfaceless), which also gives llvmpipe,
//      software GL on the CPU, where a machine has no GPU; the same shaders then run there.
// Debug builds (no NDEBUG) ask for a debug context and print GL debug messages to stderr.
//
// The environment variable SMOKE_GPU_DEVICE overrides EglOptions::platform, for operators and
// for tests of the no-GPU path: "none" (no device: Create fails with Unavailable), "device",
// "device:N" (EGL device N only), "surfaceless", or "auto".
//
// Errors: Unavailable when no platform gives a usable GLES 3.1 context (the message lists what
// each one answered, EGL errors by name); Unavailable also when the context lacks the compute
// limits asked for in EglOptions::compute; InvalidArgument for a malformed SMOKE_GPU_DEVICE.
// Thread-safety: a context is current on one thread at a time; callers call MakeCurrent() on the
// thread that issues GL calls. Contexts on the same EGL display share it safely. A display that
// has given out a context stays initialised until the process exits (terminating it would make
// Mesa unload and later reload its driver); one that gave none is terminated when Create is done
// with it.
#ifndef SMOKE_GL_EGL_CONTEXT_H_
#define SMOKE_GL_EGL_CONTEXT_H_

#include <memory>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace smoke::gl {

enum class EglPlatform { kAuto, kDevice, kSurfaceless, kNone };

// Compute limits a caller's shaders need; a context below them is skipped like a missing one.
struct ComputeRequirements {
  int work_group_invocations = 128;  // GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS
  int work_group_size_x = 128;  // GL_MAX_COMPUTE_WORK_GROUP_SIZE[0]
  int storage_blocks = 4;  // GL_MAX_COMPUTE_SHADER_STORAGE_BLOCKS
  int storage_bindings = 4;  // GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS
};

struct EglOptions {
  EglPlatform platform = EglPlatform::kAuto;
  // kDevice: the EGL device to use; -1 tries every device, hardware first.
  int device_index = -1;
  // false: software renderers (llvmpipe, softpipe, SwiftShader) count as unavailable, so that
  // BACKEND_AUTO does not pick a GPU backend emulated on the CPU over the optimised CPU one.
  bool allow_software = true;
  // Unset: no compute limits are checked (rendering only needs GLES 3.1 itself).
  std::optional<ComputeRequirements> compute;
};

class EglContext {
 public:
  static absl::StatusOr<std::unique_ptr<EglContext>> Create(const EglOptions& options = {});

  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;
  ~EglContext();

  // Makes the context current on the calling thread (cheap when it already is).
  absl::Status MakeCurrent() const;

  // GL_RENDERER, for example "NVIDIA H100 80GB HBM3/PCIe/SSE2" or "llvmpipe (LLVM 15.0.6, 256
  // bits)".
  const std::string& renderer() const { return renderer_; }
  // Which platform gave the context: "device 0", "surfaceless".
  const std::string& platform() const { return platform_; }
  bool software() const { return software_; }

 private:
  EglContext() = default;

  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  std::string renderer_;
  std::string platform_;
  bool software_ = false;
};

}  // namespace smoke::gl

#endif  // SMOKE_GL_EGL_CONTEXT_H_
