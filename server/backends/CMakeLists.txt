# smoke_backends: picks a solver backend (reference, cpu, gpu, auto) for every binary, so that
# smoke_sim never depends on smoke_gpu.
add_library(smoke_backends STATIC backend_factory.cc)
target_include_directories(smoke_backends PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_backends
  PUBLIC smoke_sim absl::status absl::statusor
  PRIVATE smoke_gpu absl::strings smoke_warnings)
