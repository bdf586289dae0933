// The one place that turns EGL and GL error codes into absl::Status, naming the error
// ("EGL_BAD_DISPLAY", "GL_OUT_OF_MEMORY") and the call that raised it.
//
//   if (!eglInitialize(display, &major, &minor)) return EglError("eglInitialize");
//   glDispatchCompute(groups, 1, 1);
//   RETURN_IF_ERROR(CheckGl("glDispatchCompute(particle_update)"));
//
// Codes: GL_OUT_OF_MEMORY is ResourceExhausted, a lost context (EGL_CONTEXT_LOST,
// GL_CONTEXT_LOST) Unavailable, anything else Internal (a bug in our calls). Thread-safety: as
// the EGL/GL calls themselves (the GL error flag belongs to the current context).
#ifndef SMOKE_GL_GL_STATUS_H_
#define SMOKE_GL_GL_STATUS_H_

#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace smoke::gl {

// "EGL_BAD_ALLOC", or "EGL error 0x300c" for an unknown code.
std::string EglErrorName(int code);
// "GL_INVALID_OPERATION", or "GL error 0x0502" for an unknown code.
std::string GlErrorName(unsigned code);

// The status for the EGL call `what` that just failed (reads eglGetError()).
absl::Status EglError(absl::string_view what);
// OK when no GL error is pending; else the status naming every pending error and `what`.
absl::Status CheckGl(absl::string_view what);

// The info log of a shader (`is_program` false) or a program object: what the compiler or linker
// said, for the error message of a failed compile or link.
std::string GlInfoLog(unsigned object, bool is_program);

}  // namespace smoke::gl

// Returns from the enclosing function when `expr` (an absl::Status) is not OK.
#define SMOKE_GL_RETURN_IF_ERROR(expr)                    \
  do {                                                    \
    if (absl::Status _smoke_st = (expr); !_smoke_st.ok()) \
      return _smoke_st;                                   \
  } while (0)

#endif  // SMOKE_GL_GL_STATUS_H_
