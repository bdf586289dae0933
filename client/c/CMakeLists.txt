# libsmoke_client.so: the C API (smoke_client.h) over the C++ client library, for game engines
# and languages that cannot build against gRPC++, Abseil or protobuf (docs/client.md, "The C
# API"). The tree's static libraries are linked inside, so they are built position-independent;
# a version script exports the smoke_* functions and nothing else. Tests: tests/client_c/.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Linked into a shared object: compiled with -fPIC (for every binary of the tree that uses them).
set_target_properties(smoke_client smoke_client_connection smoke_codec smoke_proto
  PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(smoke_client_c SHARED c_status.cc connection_api.cc subscription_api.cc)
set_target_properties(smoke_client_c PROPERTIES
  OUTPUT_NAME smoke_client
  EXPORT_NAME smoke_client
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/smoke_client.map)
target_compile_definitions(smoke_client_c PRIVATE SMOKE_PROJECT_VERSION="${PROJECT_VERSION}")
target_include_directories(smoke_client_c PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(smoke_client_c PRIVATE
  smoke_client smoke_client_connection smoke_codec smoke_proto gRPC::grpc++ protobuf::libprotobuf
  absl::status absl::statusor absl::strings absl::synchronization absl::time smoke_warnings)
target_link_options(smoke_client_c PRIVATE
  "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/smoke_client.map" "LINKER:--no-undefined")

# cmake --install: the header, the library, a CMake package (find_package(smoke_client) gives
# smoke_client::smoke_client) and smoke_client.pc, all in component smoke_client_c. Not for a
# sanitizer build: its library needs the sanitizer runtime (and, for TSan, the tree's
# smoke_tsan_absl_annotations) in every program that loads it.
if(SMOKE_SANITIZE)
  return()
endif()
set(smoke_client_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/smoke_client)
install(TARGETS smoke_client_c EXPORT smoke_client_targets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT smoke_client_c
    NAMELINK_COMPONENT smoke_client_c)
install(FILES smoke_client.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT smoke_client_c)
install(EXPORT smoke_client_targets NAMESPACE smoke_client:: FILE smoke_client-targets.cmake
  DESTINATION ${smoke_client_cmake_dir} COMPONENT smoke_client_c)
configure_package_config_file(smoke_client-config.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/smoke_client-config.cmake
  INSTALL_DESTINATION ${smoke_client_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/smoke_client-config-version.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/smoke_client-config.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/smoke_client-config-version.cmake
  DESTINATION ${smoke_client_cmake_dir} COMPONENT smoke_client_c)
# The .pc finds its prefix from where it lies (${pcfiledir}), so any --prefix works.
file(RELATIVE_PATH smoke_client_pc_to_prefix "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
string(REGEX REPLACE "/$" "" smoke_client_pc_to_prefix "${smoke_client_pc_to_prefix}")
configure_file(smoke_client.pc.in ${CMAKE_CURRENT_BINARY_DIR}/smoke_client.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/smoke_client.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT smoke_client_c)
