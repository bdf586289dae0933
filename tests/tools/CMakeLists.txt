set(tools_test_sources sim_runner_test.cc)
set(tools_test_libs smoke_sim_runner)
# The validation matrix reader lives with the benches (bench/fidelity), built when they are.
if(SMOKE_BUILD_BENCH)
  list(APPEND tools_test_sources validation_matrix_test.cc)
  list(APPEND tools_test_libs smoke_fidelity)
endif()
smoke_add_test(tools_test SOURCES ${tools_test_sources} LIBS ${tools_test_libs})
