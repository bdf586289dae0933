# bench_soak: soak test of smoke-server (subscribe/cancel cycles, stalled readers, mid-stream
# disconnects, room churn) with its memory and failure counts (docs/server.md).
add_executable(bench_soak bench_soak.cc)
target_link_libraries(bench_soak PRIVATE smoke_proto gRPC::grpc++ absl::flags absl::flags_parse
  absl::flags_usage absl::strings absl::synchronization absl::time smoke_warnings)
add_dependencies(bench_soak smoke-server)
