# End-to-end: the smoke-server binary, a gRPC client, the codec and the renderer together.
smoke_add_test(e2e_test
  SOURCES smoke_server_render_test.cc
  LIBS smoke_render smoke_codec smoke_client_connection gRPC::grpc++ protobuf::libprotobuf
  LABELS e2e)
add_dependencies(e2e_test smoke-server)
target_compile_definitions(e2e_test PRIVATE
  SMOKE_SERVER_BINARY="$<TARGET_FILE:smoke-server>"
  SMOKE_SCENARIO_FILE="${PROJECT_SOURCE_DIR}/scenarios/closed-room.textproto")
