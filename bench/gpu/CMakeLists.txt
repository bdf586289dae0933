# bench_gpu: particle-steps per second of the GPU backend (split into splat, update and
# compaction) next to the CPU backends, for 100k, 1M and 10M particles.
add_executable(bench_gpu gpu_bench.cc)
target_link_libraries(bench_gpu
  PRIVATE smoke_gpu smoke_sim smoke_report absl::flags absl::flags_parse absl::flags_usage absl::strings
          absl::str_format smoke_warnings)
