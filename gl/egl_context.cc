#include "gl/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl31.h>
#include <GLES2/gl2ext.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "gl/gl_status.h"

namespace smoke::gl {
namespace {

// EGL displays are not reference counted: eglTerminate ends every context on them. Contexts on
// one display share it through this count. A display that has given out a usable context stays
// initialised after its last context goes, until the process exits: terminating it makes Mesa
// unload its driver (dlclose), so the next context would load and initialise it again, and what
// the driver keeps in its own globals is lost at each unload (Mesa 22.3's swrast_dri.so keeps
// the executable heap of its run-time assembler, rtasm, there once it has drawn: a 10 MiB
// mapping and two u_mm blocks, which LeakSanitizer reports as leaked once the module is gone).
// A display that never gave a usable context is terminated as soon as no caller holds it.
class DisplayRegistry {
 public:
  static DisplayRegistry& Get() {
    static DisplayRegistry* registry = new DisplayRegistry;
    return *registry;
  }
  // Initialises `display` unless it already is.
  absl::Status Acquire(EGLDisplay display) {
    absl::MutexLock lock(&mu_);
    Use& use = uses_[display];
    if (!use.initialised) {
      EGLint major = 0;
      EGLint minor = 0;
      if (!eglInitialize(display, &major, &minor)) {
        uses_.erase(display);
        return EglError("eglInitialize");
      }
      use.initialised = true;
    }
    ++use.holders;
    return absl::OkStatus();
  }
  // `display` has given out a usable context: it is never terminated from now on.
  void Keep(EGLDisplay display) {
    absl::MutexLock lock(&mu_);
    auto it = uses_.find(display);
    if (it != uses_.end()) it->second.keep = true;
  }
  void Release(EGLDisplay display) {
    absl::MutexLock lock(&mu_);
    auto it = uses_.find(display);
    if (it == uses_.end() || it->second.holders == 0) return;
    if (--it->second.holders == 0 && !it->second.keep) {
      eglTerminate(display);
      uses_.erase(it);
    }
  }

 private:
  struct Use {
    int holders = 0;  // Acquire calls not yet released
    bool initialised = false;
    bool keep = false;
  };
  absl::Mutex mu_;
  std::map<EGLDisplay, Use> uses_ ABSL_GUARDED_BY(mu_);
};

template <typename F>
F Proc(const char* name) {
  return reinterpret_cast<F>(eglGetProcAddress(name));
}

bool HasExtension(const char* list, absl::string_view name) {
  if (list == nullptr) return false;
  for (absl::string_view ext : absl::StrSplit(list, ' ')) {
    if (ext == name) return true;
  }
  return false;
}

#ifndef NDEBUG
void GL_APIENTRY PrintDebugMessage(GLenum /*source*/, GLenum type, GLuint id, GLenum severity,
                                   GLsizei /*length*/, const GLchar* message,
                                   const void* /*user*/) {
  if (severity == GL_DEBUG_SEVERITY_NOTIFICATION_KHR) return;
  std::fprintf(stderr, "smoke gl: GL debug (type 0x%x, id %u): %s\n", type, id, message);
}
#endif

struct Candidate {
  EGLDisplay display;
  std::string name;
  bool software_device;  // the EGL device says so (EGL_MESA_device_software)
};

// Lists the displays to try for `options`, in order, and why others are missing.
std::vector<Candidate> Candidates(const EglOptions& options, std::vector<std::string>* notes) {
  std::vector<Candidate> out;
  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  auto get_platform_display = Proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (get_platform_display == nullptr) {
    notes->push_back("eglGetPlatformDisplayEXT missing");
    return out;
  }
  const bool want_device =
      options.platform == EglPlatform::kAuto || options.platform == EglPlatform::kDevice;
  const bool want_surfaceless =
      options.platform == EglPlatform::kAuto || options.platform == EglPlatform::kSurfaceless;
  std::vector<Candidate> software_devices;
  if (want_device) {
    auto query_devices = Proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
    auto query_device_string = Proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
    if (!HasExtension(client_ext, "EGL_EXT_platform_device") || query_devices == nullptr) {
      notes->push_back("device platform: EGL_EXT_platform_device not offered");
    } else {
      EGLint count = 0;
      std::vector<EGLDeviceEXT> devices(16);
      if (!query_devices(static_cast<EGLint>(devices.size()), devices.data(), &count)) {
        notes->push_back(absl::StrCat("device platform: ", EglError("eglQueryDevicesEXT").message()));
        count = 0;
      }
      if (options.device_index >= count) {
        notes->push_back(absl::StrCat("device platform: no EGL device ", options.device_index,
                                      " (", count, " found)"));
      }
      for (EGLint i = 0; i < count; ++i) {
        if (options.device_index >= 0 && i != options.device_index) continue;
        const char* ext = query_device_string != nullptr
                              ? query_device_string(devices[static_cast<size_t>(i)], EGL_EXTENSIONS)
                              : nullptr;
        const bool software = HasExtension(ext, "EGL_MESA_device_software");
        EGLDisplay display = get_platform_display(EGL_PLATFORM_DEVICE_EXT,
                                                  devices[static_cast<size_t>(i)], nullptr);
        if (display == EGL_NO_DISPLAY) {
          notes->push_back(absl::StrCat("device ", i, ": ",
                                        EglError("eglGetPlatformDisplayEXT").message()));
          continue;
        }
        (software ? software_devices : out).push_back({display, absl::StrCat("device ", i), software});
      }
    }
  }
  if (want_surfaceless) {
    if (!HasExtension(client_ext, "EGL_MESA_platform_surfaceless")) {
      notes->push_back("surfaceless platform: EGL_MESA_platform_surfaceless not offered");
    } else {
      EGLDisplay display =
          get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      if (display == EGL_NO_DISPLAY) {
        notes->push_back(absl::StrCat("surfaceless: ",
                                      EglError("eglGetPlatformDisplayEXT").message()));
      } else {
        out.push_back({display, "surfaceless", false});
      }
    }
  }
  out.insert(out.end(), software_devices.begin(), software_devices.end());
  return out;
}

bool IsSoftwareRenderer(absl::string_view renderer) {
  return absl::StrContains(renderer, "llvmpipe") || absl::StrContains(renderer, "softpipe") ||
         absl::StrContains(renderer, "SwiftShader");
}

// Checks the compute limits the caller's shaders rely on.
absl::Status CheckComputeLimits(const ComputeRequirements& need) {
  GLint invocations = 0;
  GLint size_x = 0;
  GLint blocks = 0;
  GLint bindings = 0;
  glGetIntegerv(GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS, &invocations);
  glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_SIZE, 0, &size_x);
  glGetIntegerv(GL_MAX_COMPUTE_SHADER_STORAGE_BLOCKS, &blocks);
  glGetIntegerv(GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS, &bindings);
  SMOKE_GL_RETURN_IF_ERROR(CheckGl("reading compute limits"));
  if (invocations < need.work_group_invocations || size_x < need.work_group_size_x ||
      blocks < need.storage_blocks || bindings < need.storage_bindings) {
    return absl::UnavailableError(absl::StrCat(
        "compute limits too small: work group invocations ", invocations, ", size x ", size_x,
        ", storage blocks ", blocks, ", storage bindings ", bindings, " (need ",
        need.work_group_invocations, ", ", need.work_group_size_x, ", ", need.storage_blocks,
        ", ", need.storage_bindings, ")"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::unique_ptr<EglContext>> EglContext::Create(const EglOptions& requested) {
  EglOptions options = requested;
  if (const char* env = std::getenv("SMOKE_GPU_DEVICE"); env != nullptr && *env != '\0') {
    const absl::string_view value = env;
    int index = 0;
    if (value == "none") {
      options.platform = EglPlatform::kNone;
    } else if (value == "auto") {
      options.platform = EglPlatform::kAuto;
    } else if (value == "surfaceless") {
      options.platform = EglPlatform::kSurfaceless;
    } else if (value == "device") {
      options.platform = EglPlatform::kDevice;
    } else if (absl::StartsWith(value, "device:") &&
               absl::SimpleAtoi(value.substr(7), &index) && index >= 0) {
      options.platform = EglPlatform::kDevice;
      options.device_index = index;
    } else {
      return absl::InvalidArgumentError(absl::StrCat(
          "SMOKE_GPU_DEVICE: expected none, auto, device, device:N or surfaceless, got \"", value,
          "\""));
    }
  }
  if (options.platform == EglPlatform::kNone) {
    return absl::UnavailableError("no EGL device: disabled (EGL platform none)");
  }

  std::vector<std::string> notes;
  for (const Candidate& candidate : Candidates(options, &notes)) {
    if (absl::Status st = DisplayRegistry::Get().Acquire(candidate.display); !st.ok()) {
      notes.push_back(absl::StrCat(candidate.name, ": ", st.message()));
      continue;
    }
    // From here, `display` is released on every path that does not keep the context.
    auto fail = [&](absl::string_view why) {
      notes.push_back(absl::StrCat(candidate.name, ": ", why));
      DisplayRegistry::Get().Release(candidate.display);
    };
    if (candidate.software_device && !options.allow_software) {
      fail("software device skipped");
      continue;
    }
    if (!eglBindAPI(EGL_OPENGL_ES_API)) {
      fail(EglError("eglBindAPI(EGL_OPENGL_ES_API)").message());
      continue;
    }
    const char* display_ext = eglQueryString(candidate.display, EGL_EXTENSIONS);
    if (!HasExtension(display_ext, "EGL_KHR_surfaceless_context")) {
      fail("EGL_KHR_surfaceless_context not offered");
      continue;
    }
    const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT,
                                     EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint config_count = 0;
    if (!eglChooseConfig(candidate.display, config_attribs, &config, 1, &config_count) ||
        config_count < 1) {
      if (!HasExtension(display_ext, "EGL_KHR_no_config_context")) {
        fail(config_count < 1 ? "no GLES 3 config" : EglError("eglChooseConfig").message());
        continue;
      }
      config = EGL_NO_CONFIG_KHR;
    }
    std::vector<EGLint> context_attribs = {EGL_CONTEXT_MAJOR_VERSION, 3,
                                           EGL_CONTEXT_MINOR_VERSION, 1};
#ifndef NDEBUG
    context_attribs.insert(context_attribs.end(), {EGL_CONTEXT_OPENGL_DEBUG, EGL_TRUE});
#endif
    context_attribs.push_back(EGL_NONE);
    EGLContext context =
        eglCreateContext(candidate.display, config, EGL_NO_CONTEXT, context_attribs.data());
    if (context == EGL_NO_CONTEXT) {
      fail(EglError("eglCreateContext(GLES 3.1)").message());
      continue;
    }
    std::unique_ptr<EglContext> out(new EglContext);
    out->display_ = candidate.display;
    out->context_ = context;
    out->platform_ = candidate.name;
    if (absl::Status st = out->MakeCurrent(); !st.ok()) {
      notes.push_back(absl::StrCat(candidate.name, ": ", st.message()));
      continue;  // the destructor releases the context and the display
    }
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    out->renderer_ = renderer != nullptr ? renderer : "unknown";
    out->software_ = candidate.software_device || IsSoftwareRenderer(out->renderer_);
    if (out->software_ && !options.allow_software) {
      notes.push_back(absl::StrCat(candidate.name, ": software renderer ", out->renderer_,
                                   " skipped"));
      continue;
    }
    absl::Status limits =
        options.compute.has_value() ? CheckComputeLimits(*options.compute) : absl::OkStatus();
    if (!limits.ok()) {
      notes.push_back(absl::StrCat(candidate.name, " (", out->renderer_, "): ", limits.message()));
      continue;
    }
#ifndef NDEBUG
    const auto* gl_ext = reinterpret_cast<const char*>(glGetString(GL_EXTENSIONS));
    auto callback = Proc<PFNGLDEBUGMESSAGECALLBACKKHRPROC>("glDebugMessageCallbackKHR");
    if (HasExtension(gl_ext, "GL_KHR_debug") && callback != nullptr) {
      glEnable(GL_DEBUG_OUTPUT_KHR);
      callback(PrintDebugMessage, nullptr);
    }
#endif
    DisplayRegistry::Get().Keep(candidate.display);
    return out;
  }
  return absl::UnavailableError(absl::StrCat("no usable EGL device with OpenGL ES 3.1: ",
                                             notes.empty() ? "none found"
                                                           : absl::StrJoin(notes, "; ")));
}

EglContext::~EglContext() {
  if (context_ != nullptr) {
    if (eglGetCurrentContext() == context_) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
    eglDestroyContext(display_, context_);
  }
  if (display_ != nullptr) DisplayRegistry::Get().Release(display_);
}

absl::Status EglContext::MakeCurrent() const {
  if (eglGetCurrentContext() == context_) return absl::OkStatus();
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
    return EglError("eglMakeCurrent");
  }
  return absl::OkStatus();
}

}  // namespace smoke::gl
