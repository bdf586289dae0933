# smoke_gl: the headless EGL + OpenGL ES 3.1 context and the one EGL/GL error-naming helper,
# shared by the GPU solver (server/gpu) and the client's renderer (client/render). A leaf: it
# depends on nothing of ours, so the client never depends on server/.
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET GLOBAL egl)
pkg_check_modules(GLESV2 REQUIRED IMPORTED_TARGET GLOBAL glesv2)

add_library(smoke_gl STATIC
  egl_context.cc
  gl_status.cc
)
target_include_directories(smoke_gl PUBLIC ${PROJECT_SOURCE_DIR})
# Users issue GL calls themselves, so the GL libraries are part of the interface.
target_link_libraries(smoke_gl
  PUBLIC absl::status absl::statusor absl::strings PkgConfig::EGL PkgConfig::GLESV2
  PRIVATE absl::str_format absl::synchronization smoke_warnings)
