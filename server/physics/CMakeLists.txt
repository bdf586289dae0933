# smoke_physics: pure, SI-unit fire-engineering correlations (HRR curves, plume, tenability).
# Depends on nothing of ours; the simulation may use it, never the other way round.
add_library(smoke_physics STATIC
  hrr_curve.cc
  plume.cc
  tenability.cc
)
target_include_directories(smoke_physics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_physics
  PUBLIC absl::status absl::statusor absl::strings
  PRIVATE smoke_warnings)
