# smoke_sim: the multi-sampling smoke model on the CPU (no gRPC, no GL).
add_library(smoke_sim STATIC
  birth_ledger.cc
  cell_map.cc
  compression_flow.cc
  cpu_solver.cc
  curve_recipe.cc
  emission_plan.cc
  emitter.cc
  model_params.cc
  model_tables.cc
  opening_flow.cc
  reference_solver.cc
  sample_pattern.cc
  simulation.cc
  simulation_state.cc
  solver.cc
  space_surface.cc
  thread_pool.cc
  room_observer.cc
  vertical_profile.cc
)
target_include_directories(smoke_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_sim
  PUBLIC smoke_proto smoke_physics smoke_rng absl::status absl::statusor absl::strings absl::synchronization
         Threads::Threads
  PRIVATE smoke_warnings)
