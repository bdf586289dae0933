smoke_add_test(physics_test
  SOURCES
    hrr_curve_test.cc
    plume_test.cc
    tenability_test.cc
  LIBS smoke_physics)
