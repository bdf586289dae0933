# smoke_client: the thin game client's library (connection, room replica); the CLI tools are in
# tools/. See docs/client.md.
add_library(smoke_client_connection STATIC connection.cc)
target_include_directories(smoke_client_connection PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_client_connection
  PUBLIC smoke_proto gRPC::grpc++ absl::status absl::statusor absl::time
  PRIVATE absl::strings smoke_warnings)

# The game client's library: Subscribe stream with reconnects, room replica and snapshots,
# recordings (docs/client.md).
# Recordings check their records with zlib's CRC-32.
find_package(ZLIB REQUIRED)
add_library(smoke_client STATIC
  frame_recording.cc frame_subscription.cc reconnect_backoff.cc room_replica.cc)
target_link_libraries(smoke_client
  PUBLIC smoke_client_connection smoke_codec smoke_proto gRPC::grpc++ absl::status
    absl::statusor absl::synchronization absl::time absl::strings
  PRIVATE absl::str_format ZLIB::ZLIB smoke_warnings)
add_subdirectory(examples)
add_subdirectory(c)

add_subdirectory(render)
# Scenario checking, previews (PNG plan and section of the cell map) and playback against a
# server (smoke-scenario; client/scenario_player.h, client/scenario_preview.h).
add_library(smoke_client_scenario STATIC scenario_check.cc scenario_player.cc scenario_preview.cc)
target_link_libraries(smoke_client_scenario
  PUBLIC smoke_client_connection smoke_clock smoke_proto smoke_image absl::status absl::statusor
    absl::time
  PRIVATE smoke_scenario smoke_sim absl::strings absl::str_format smoke_warnings)

add_subdirectory(tools)
add_subdirectory(python)
