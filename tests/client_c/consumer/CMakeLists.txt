# A program outside the tree that uses the installed C API (tests/client_c/install_test.sh).
cmake_minimum_required(VERSION 3.25)
project(smoke_client_consumer LANGUAGES C)
find_package(smoke_client 0.1 REQUIRED CONFIG)
add_executable(consumer consumer.c)
set_target_properties(consumer PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(consumer PRIVATE smoke_client::smoke_client)
