# Persistence (smoke-server --state-dir): the simulation's save and restore, the state files, and
# the real server binary killed and restarted on its state directory.
smoke_add_test(persistence_test
  SOURCES
    server_restart_test.cc
    simulation_state_test.cc
    state_store_test.cc
    state_saver_test.cc
    ../server/test_server.cc
  LIBS smoke_service smoke_backends smoke_sim smoke_scenario gRPC::grpc++ absl::synchronization absl::time
  LABELS persistence)
add_dependencies(persistence_test smoke-server)
target_compile_definitions(persistence_test PRIVATE SMOKE_SERVER_BINARY="$<TARGET_FILE:smoke-server>")
