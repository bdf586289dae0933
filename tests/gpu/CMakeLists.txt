smoke_add_test(gpu_test
  SOURCES
    gpu_failure_test.cc
    gpu_parity_test.cc
    gpu_solver_test.cc
    ../support/solver_suite.cc
  LIBS smoke_gpu smoke_backends smoke_sim)
