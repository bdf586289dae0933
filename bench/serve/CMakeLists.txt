# bench_serve: a load-generating client process for smoke-server (docs/server.md).
add_executable(bench_serve bench_serve.cc)
target_link_libraries(bench_serve PRIVATE smoke_proto gRPC::grpc++ absl::flags absl::flags_parse
  absl::flags_usage absl::strings absl::str_format absl::synchronization absl::time smoke_warnings)
add_dependencies(bench_serve smoke-server)
