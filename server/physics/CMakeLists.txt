# smoke_physics: pure, SI-unit fire-engineering correlations (HRR curves, plume, smoke production,
# vent flow, two-zone reduction, tenability). Reads the scenario proto's fire messages; depends on
# nothing else of ours. The simulation uses it, never the other way round.
add_library(smoke_physics STATIC
  fire_spec.cc
  hrr_curve.cc
  nfpa92_filling.cc
  plume.cc
  smoke_source.cc
  tenability.cc
  two_zone.cc
  vent_flow.cc
)
target_include_directories(smoke_physics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_physics
  PUBLIC smoke_proto absl::status absl::statusor absl::strings
  PRIVATE smoke_warnings)
