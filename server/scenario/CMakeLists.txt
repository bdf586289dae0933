# smoke_scenario: reads `.textproto` scenario files (scenarios/README.md), resolves a room's mesh
# into obstacles (mesh_import.h, with assimp) and validates scenarios, whatever their source,
# before they reach the simulation.
# assimp is found here rather than at the top level: tests/fuzz builds this folder on its own.
find_package(assimp REQUIRED)
add_library(smoke_scenario STATIC
  mesh_import.cc
  scenario_loader.cc
  scenario_validator.cc
)
target_link_libraries(smoke_scenario
  PUBLIC smoke_proto smoke_sim absl::status absl::statusor
  PRIVATE smoke_warnings absl::strings absl::flat_hash_map assimp::assimp)
