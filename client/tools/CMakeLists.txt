# Connection flags shared by smoke-client and smoke-scenario.
add_library(smoke_client_flags STATIC connection_flags.cc)
target_link_libraries(smoke_client_flags
  PUBLIC smoke_client_connection absl::statusor
  PRIVATE absl::flags smoke_warnings)

# smoke-scenario: checks scenario files and plays them against a server (client-side events or
# server-side playback).
add_executable(smoke-scenario smoke_scenario_main.cc)
target_link_libraries(smoke-scenario PRIVATE smoke_client_scenario smoke_client_flags
  absl::flags absl::flags_parse absl::flags_usage absl::flags_reflection absl::strings
  smoke_warnings)

# smoke-client: watch, record, replay and render a room's frame stream (docs/client.md).
add_library(smoke_client_commands STATIC
  control_command.cc record_command.cc render_frames.cc replay_command.cc subscribe_flags.cc
  watch_command.cc)
target_link_libraries(smoke_client_commands
  PUBLIC smoke_client smoke_render absl::status absl::statusor absl::time
  PRIVATE absl::flags absl::strings absl::str_format smoke_warnings)
add_executable(smoke-client smoke_client_main.cc)
target_link_libraries(smoke-client PRIVATE smoke_client_commands smoke_client_flags
  absl::flags absl::flags_parse absl::flags_reflection absl::strings smoke_warnings)
