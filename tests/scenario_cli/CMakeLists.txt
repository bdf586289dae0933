# smoke-scenario end to end (ctest names ScenarioCli*, ScenarioPreview*): the binary as a child
# process against an in-process smoke-server on a loopback port, the playback and preview
# libraries, and short behavioural runs of the training scenarios in smoke-sim.
smoke_add_test(scenario_cli_test
  SOURCES scenario_cli_test.cc scenario_behaviour_test.cc scenario_preview_test.cc
    ../server/test_server.cc
  LIBS smoke_client_scenario smoke_service gRPC::grpc++ absl::strings absl::synchronization
  LABELS client)
add_dependencies(scenario_cli_test smoke-scenario smoke-sim)
target_compile_definitions(scenario_cli_test PRIVATE
  SMOKE_SCENARIO_BIN="$<TARGET_FILE:smoke-scenario>" SMOKE_SIM_BIN="$<TARGET_FILE:smoke-sim>"
  SMOKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
