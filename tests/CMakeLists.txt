find_package(GTest REQUIRED)
include(GoogleTest)

add_library(smoke_test_support INTERFACE)
target_include_directories(smoke_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_test_support INTERFACE GTest::gmock GTest::gtest_main absl::status
  absl::statusor absl::strings)

# smoke_add_test(NAME SOURCES... LIBS ...): one GoogleTest binary, every test registered in CTest.
function(smoke_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE smoke_test_support smoke_warnings ${ARG_LIBS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

add_subdirectory(sim)
add_subdirectory(scenario)
add_subdirectory(report)
add_subdirectory(tools)
add_subdirectory(codec)
add_subdirectory(gpu)
add_subdirectory(physics)
add_subdirectory(server)
