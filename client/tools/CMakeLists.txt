# Connection flags shared by smoke-client and smoke-scenario.
add_library(smoke_client_flags STATIC connection_flags.cc)
target_link_libraries(smoke_client_flags
  PUBLIC smoke_client_connection absl::statusor
  PRIVATE absl::flags smoke_warnings)
