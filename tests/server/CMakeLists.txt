# The smoke-server suites: end-to-end over a real loopback channel (tests/server/test_server.h).
find_program(SMOKE_OPENSSL openssl)
smoke_add_test(smoke_server_test
  SOURCES
    auth_test.cc
    bad_request_test.cc
    ecosystem_test.cc
    hardening_test.cc
    room_lifecycle_test.cc
    stream_test.cc
    test_server.cc
    tls_test.cc
  LIBS smoke_service smoke_codec gRPC::grpc++ absl::synchronization absl::time absl::strings
  LABELS server)
target_compile_definitions(smoke_server_test PRIVATE SMOKE_OPENSSL="${SMOKE_OPENSSL}")

add_test(NAME SmokeServerBinary.HelpLoopbackAndSigterm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/smoke_server_sigterm_test.sh $<TARGET_FILE:smoke-server>)
set_tests_properties(SmokeServerBinary.HelpLoopbackAndSigterm PROPERTIES LABELS server TIMEOUT 60)
