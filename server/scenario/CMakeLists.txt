# smoke_scenario: reads `.textproto` scenario files (scenarios/README.md) and validates scenarios,
# whatever their source, before they reach the simulation.
add_library(smoke_scenario STATIC
  scenario_loader.cc
  scenario_validator.cc
)
target_link_libraries(smoke_scenario
  PUBLIC smoke_proto smoke_sim absl::status absl::statusor
  PRIVATE smoke_warnings absl::strings absl::flat_hash_map)
