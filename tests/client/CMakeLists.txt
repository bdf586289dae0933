# The client suites: the library against a real in-process smoke-server on loopback
# (tests/server/test_server.h), the recording format, and the smoke-client binary.
smoke_add_test(smoke_client_test
  SOURCES
    frame_recording_test.cc
    reconnect_backoff_test.cc
    room_replica_test.cc
    scenario_player_test.cc
    smoke_client_cli_test.cc
    ${PROJECT_SOURCE_DIR}/tests/server/test_server.cc
  LIBS smoke_client smoke_client_scenario smoke_service smoke_codec gRPC::grpc++
    absl::synchronization absl::time absl::strings absl::str_format
  LABELS client)
add_dependencies(smoke_client_test smoke-client smoke_client_example)
target_compile_definitions(smoke_client_test PRIVATE
  SMOKE_CLIENT_BINARY="$<TARGET_FILE:smoke-client>"
  SMOKE_CLIENT_EXAMPLE_BINARY="$<TARGET_FILE:smoke_client_example>")
