# bench_fidelity: our model against the FDS reference cases (shared/reference/fds).
add_library(smoke_fidelity STATIC fds_reference.cc fidelity_case.cc nfpa92_family.cc
            validation_matrix.cc)
target_include_directories(smoke_fidelity PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_fidelity
  PUBLIC smoke_proto absl::status absl::statusor
  PRIVATE smoke_sim smoke_backends smoke_scenario smoke_physics absl::strings smoke_warnings)

add_executable(bench_fidelity bench_fidelity.cc)
target_compile_definitions(bench_fidelity PRIVATE
  SMOKE_FDS_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/../shared/reference/fds"
  SMOKE_FIDELITY_MATRIX="${PROJECT_SOURCE_DIR}/bench/fidelity/matrix.csv"
  SMOKE_REPO_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_fidelity
  PRIVATE smoke_fidelity smoke_scenario smoke_sim_runner smoke_report absl::flags
          absl::flags_parse absl::flags_usage absl::strings absl::str_format smoke_warnings)
