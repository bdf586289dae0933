# The randomised stress suite (docs/reliability.md): ctest label `stress`, test names Stress*.
# The default run is bounded (about a minute for the label on two cores); SMOKE_STRESS_CASES /
# SMOKE_STRESS_SECONDS make a long one, SMOKE_STRESS_SEED replays one case.
smoke_add_test(stress_test
  SOURCES
    stress_case.cc
    stress_config.cc
    stress_test.cc
  LIBS smoke_sim smoke_scenario smoke_backends
  LABELS stress)
