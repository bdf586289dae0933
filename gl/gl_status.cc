#include "gl/gl_status.h"

#include <algorithm>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl31.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace smoke::gl {

std::string EglErrorName(int code) {
  switch (code) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE: return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP: return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW: return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE: return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST: return "EGL_CONTEXT_LOST";
#ifdef EGL_BAD_DEVICE_EXT
    case EGL_BAD_DEVICE_EXT: return "EGL_BAD_DEVICE_EXT";
#endif
    default: return absl::StrFormat("EGL error 0x%04x", code);
  }
}

std::string GlErrorName(unsigned code) {
  switch (code) {
    case GL_NO_ERROR: return "GL_NO_ERROR";
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    case 0x0507: return "GL_CONTEXT_LOST";
    default: return absl::StrFormat("GL error 0x%04x", code);
  }
}

absl::Status EglError(absl::string_view what) {
  const EGLint code = eglGetError();
  const std::string message = absl::StrCat(what, " failed: ", EglErrorName(code));
  switch (code) {
    case EGL_BAD_ALLOC: return absl::ResourceExhaustedError(message);
    case EGL_CONTEXT_LOST: return absl::UnavailableError(message);
    default: return absl::InternalError(message);
  }
}

absl::Status CheckGl(absl::string_view what) {
  std::string names;
  absl::StatusCode code = absl::StatusCode::kOk;
  // The error flags are a set: read until clear (bounded, in case a lost context repeats one).
  for (int i = 0; i < 8; ++i) {
    const GLenum error = glGetError();
    if (error == GL_NO_ERROR) break;
    absl::StrAppend(&names, names.empty() ? "" : ", ", GlErrorName(error));
    if (error == 0x0507) {
      code = absl::StatusCode::kUnavailable;
    } else if (error == GL_OUT_OF_MEMORY && code != absl::StatusCode::kUnavailable) {
      code = absl::StatusCode::kResourceExhausted;
    } else if (code == absl::StatusCode::kOk) {
      code = absl::StatusCode::kInternal;
    }
  }
  if (code == absl::StatusCode::kOk) return absl::OkStatus();
  return absl::Status(code, absl::StrCat(what, ": ", names));
}

std::string GlInfoLog(unsigned object, bool is_program) {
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

}  // namespace smoke::gl
