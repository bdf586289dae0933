# smoke_gpu: the model on the GPU through a headless EGL context (smoke_gl) and OpenGL ES 3.1
# compute shaders (shaders/sim/). Only this module, smoke_gl, client/render and their tests
# include EGL or GL headers.
add_library(smoke_gpu STATIC
  compute_program.cc
  gl_buffer.cc
  gpu_solver.cc
)
target_include_directories(smoke_gpu PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_gpu
  PUBLIC smoke_sim smoke_gl absl::status absl::statusor absl::strings
  PRIVATE smoke_shaders absl::str_format absl::synchronization smoke_warnings)
