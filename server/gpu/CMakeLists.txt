# smoke_gpu: the model on the GPU through a headless EGL context and OpenGL ES 3.1 compute
# shaders (shaders/sim/). Only this module and its tests include EGL or GL headers.
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(GLESV2 REQUIRED IMPORTED_TARGET glesv2)

add_library(smoke_gpu STATIC
  compute_program.cc
  egl_context.cc
  gl_buffer.cc
  gl_status.cc
  gpu_solver.cc
)
target_include_directories(smoke_gpu PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_gpu
  PUBLIC smoke_sim absl::status absl::statusor absl::strings
  PRIVATE smoke_shaders PkgConfig::EGL PkgConfig::GLESV2 absl::str_format absl::synchronization
          smoke_warnings)
