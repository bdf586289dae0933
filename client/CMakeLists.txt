# smoke_client: the thin game client's library (connection, room replica); the CLI tools are in
# tools/. See docs/client.md.
add_library(smoke_client_connection STATIC connection.cc)
target_include_directories(smoke_client_connection PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_client_connection
  PUBLIC smoke_proto gRPC::grpc++ absl::status absl::statusor absl::time
  PRIVATE absl::strings smoke_warnings)

add_subdirectory(tools)
