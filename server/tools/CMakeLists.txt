# Command-line tools: smoke-sim runs a scenario offline and writes CSV tables and a PNG plot.

add_library(smoke_sim_runner STATIC sim_runner.cc)
target_include_directories(smoke_sim_runner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_sim_runner
  PUBLIC smoke_sim smoke_report absl::status absl::statusor absl::strings
  PRIVATE smoke_scenario smoke_backends absl::str_format smoke_warnings)

add_executable(smoke-sim smoke_sim_main.cc)
target_link_libraries(smoke-sim
  PRIVATE smoke_sim_runner absl::flags absl::flags_parse absl::flags_usage absl::strings
          smoke_warnings)
