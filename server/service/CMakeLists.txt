# smoke_service: rooms, the scheduler, the frame hub (encode once per setting, fan out), the
# gRPC SmokeService, auth and metrics. smoke-server is its tiny main.
add_library(smoke_service STATIC
  frame_hub.cc
  frame_setting.cc
  grpc_status.cc
  metrics_http_server.cc
  request_validation.cc
  room.cc
  room_geometry.cc
  room_registry.cc
  room_scheduler.cc
  room_simulation.cc
  server_metrics.cc
  service_log.cc
  smoke_server.cc
  state_saver.cc
  state_store.cc
  smoke_service.cc
  token_store.cc
)
target_include_directories(smoke_service PUBLIC ${PROJECT_SOURCE_DIR})
# OpenSSL (a dependency of libgrpc-dev) to check that the TLS key matches its certificate.
find_package(OpenSSL REQUIRED)
target_link_libraries(smoke_service
  PUBLIC smoke_clock smoke_proto smoke_codec smoke_sim gRPC::grpc++ absl::status absl::statusor
         absl::strings absl::synchronization absl::flat_hash_map absl::flat_hash_set absl::time
  PRIVATE smoke_backends smoke_scenario gRPC::grpc++_reflection OpenSSL::Crypto absl::str_format
          smoke_warnings)

add_executable(smoke-server smoke_server_main.cc)
target_link_libraries(smoke-server
  PRIVATE smoke_service absl::flags absl::flags_parse absl::flags_usage absl::strings
          smoke_warnings)
