add_subdirectory(sim)
add_subdirectory(scenario)
add_subdirectory(report)
add_subdirectory(tools)
