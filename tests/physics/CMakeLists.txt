smoke_add_test(physics_test
  SOURCES
    fire_spec_test.cc
    hrr_curve_test.cc
    nfpa92_filling_test.cc
    plume_test.cc
    smoke_source_test.cc
    tenability_test.cc
    two_zone_test.cc
    vent_flow_test.cc
  LIBS smoke_physics)
