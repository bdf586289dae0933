# The C API (client/c/smoke_client.h, libsmoke_client.so): C99 tests against a real smoke-server
# process, the Python ctypes example against one, and an install into a temporary prefix that a
# small C program then builds against with pkg-config and with find_package.
enable_language(C)

add_executable(smoke_client_c_test smoke_client_c_test.c server_process.c)
set_target_properties(smoke_client_c_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF)
target_compile_options(smoke_client_c_test PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Werror)
target_link_libraries(smoke_client_c_test PRIVATE smoke_client_c Threads::Threads m)
add_dependencies(smoke_client_c_test smoke-server)
find_program(SMOKE_OPENSSL openssl)
set(smoke_client_c_cases VersionAndNames ConnectErrors RoomGeometry StreamFrames StreamSettings
  UnknownRoom BadSettings CreateRoomErrors TokenRoles ConcurrentTakers)
if(SMOKE_OPENSSL)
  list(APPEND smoke_client_c_cases Tls)  # makes its certificate with the openssl CLI
else()
  message(STATUS "openssl not found: no ClientC.Tls test")
endif()
foreach(test_case IN LISTS smoke_client_c_cases)
  add_test(NAME ClientC.${test_case}
    COMMAND smoke_client_c_test $<TARGET_FILE:smoke-server> ${PROJECT_SOURCE_DIR}/scenarios
      "${SMOKE_OPENSSL}" ${test_case})
  set_tests_properties(ClientC.${test_case} PROPERTIES LABELS client TIMEOUT 120)
endforeach()

# Only the smoke_* functions leave the library: no C++ symbol of the tree or of Abseil.
add_test(NAME ClientC.ExportsOnlyTheCApi
  COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:smoke_client_c> -DNM=${CMAKE_NM}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/exported_symbols_test.cmake)
set_tests_properties(ClientC.ExportsOnlyTheCApi PROPERTIES LABELS client TIMEOUT 60)

# The last two load the library into programs built without the tree's sanitizer flags (a
# consumer compiled by the test, Debian's python3), which an instrumented library cannot run in.
if(SMOKE_SANITIZE)
  message(STATUS "SMOKE_SANITIZE: no ClientC.InstallAndBuildAgainst or ClientC.CtypesExample")
  return()
endif()

add_test(NAME ClientC.InstallAndBuildAgainst
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_COMMAND} ${PKG_CONFIG_EXECUTABLE}
    ${CMAKE_BINARY_DIR}
    ${CMAKE_CURRENT_BINARY_DIR}/install_test ${CMAKE_CURRENT_SOURCE_DIR}/consumer
    ${CMAKE_C_COMPILER})
set_tests_properties(ClientC.InstallAndBuildAgainst PROPERTIES LABELS client TIMEOUT 120)

# The ctypes example needs only the Python standard library.
find_program(SMOKE_PYTHON3_CTYPES NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SMOKE_PYTHON3_CTYPES NAMES python3)
if(SMOKE_PYTHON3_CTYPES)
  add_test(NAME ClientC.CtypesExample
    COMMAND ${SMOKE_PYTHON3_CTYPES} ${CMAKE_CURRENT_SOURCE_DIR}/ctypes_example_test.py
      $<TARGET_FILE:smoke-server> $<TARGET_FILE:smoke_client_c>
      ${PROJECT_SOURCE_DIR}/client/c/examples/ctypes_example.py
      ${PROJECT_SOURCE_DIR}/scenarios/flat.textproto)
  set_tests_properties(ClientC.CtypesExample PROPERTIES LABELS client TIMEOUT 180)
else()
  message(STATUS "python3 not found: no ClientC.CtypesExample test")
endif()
