smoke_add_test(tools_test SOURCES sim_runner_test.cc LIBS smoke_sim_runner)
