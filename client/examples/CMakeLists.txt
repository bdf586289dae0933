# A minimal game-side program on smoke_client: subscribe, read snapshots, print what it sees.
add_executable(smoke_client_example replica_example.cc)
target_link_libraries(smoke_client_example PRIVATE smoke_client smoke_warnings)
