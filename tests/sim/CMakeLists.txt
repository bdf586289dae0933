smoke_add_test(sim_test
  SOURCES
    backend_parity_test.cc
    birth_ledger_test.cc
    cell_map_test.cc
    compression_flow_test.cc
    emitter_test.cc
    model_params_test.cc
    model_tables_test.cc
    room_observer_test.cc
    sample_pattern_test.cc
    simulation_test.cc
    solver_test.cc
    stability_test.cc
    turbulent_mixing_test.cc
    ../support/solver_suite.cc
    vertical_profile_test.cc
  LIBS smoke_sim smoke_scenario)
