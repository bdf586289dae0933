# bench_sim: particle-steps per second of the solver backends (reference vs cpu).
add_executable(bench_sim sim_bench.cc)
target_link_libraries(bench_sim
  PRIVATE smoke_sim smoke_report benchmark::benchmark absl::strings absl::str_format smoke_warnings)
