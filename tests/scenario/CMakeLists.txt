smoke_add_test(scenario_test
  SOURCES mesh_import_test.cc scenario_loader_test.cc scenario_validator_test.cc
  LIBS smoke_scenario absl::strings)
# The tests load every file in scenarios/ by absolute path, never relative to the working
# directory.
target_compile_definitions(scenario_test PRIVATE SMOKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
