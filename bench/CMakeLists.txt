# Benchmarks: programs that print a table (and write CSV with --csv FILE), not tests.
find_package(benchmark REQUIRED)
add_subdirectory(sim)
add_subdirectory(codec)
add_subdirectory(gpu)
add_subdirectory(fidelity)
add_subdirectory(serve)
add_subdirectory(soak)
add_subdirectory(pareto)
