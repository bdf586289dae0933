# bench_pareto: cost per simulated second against error (vs FDS, vs a converged run of our own
# model) over cell size, dt, rho0, sample levels and backend, with the Pareto fronts.
add_library(smoke_pareto STATIC pareto_sweep.cc)
target_include_directories(smoke_pareto PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_pareto
  PUBLIC smoke_fidelity smoke_proto absl::status absl::statusor
  PRIVATE smoke_scenario smoke_sim absl::strings absl::str_format smoke_warnings)

add_executable(bench_pareto bench_pareto.cc)
target_compile_definitions(bench_pareto PRIVATE
  SMOKE_FDS_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/../shared/reference/fds"
  SMOKE_FIDELITY_MATRIX="${PROJECT_SOURCE_DIR}/bench/fidelity/matrix.csv"
  SMOKE_REPO_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_pareto
  PRIVATE smoke_pareto smoke_fidelity smoke_scenario smoke_sim_runner smoke_report absl::flags
          absl::flags_parse absl::flags_usage absl::strings absl::str_format smoke_warnings)
