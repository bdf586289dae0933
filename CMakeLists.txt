cmake_minimum_required(VERSION 3.25)
project(smoke VERSION 0.2.0 LANGUAGES CXX)

# C++20 without GNU extensions: ISO mode also keeps GCC from contracting a*b+c into FMAs, which
# the backends rely on to agree with each other bit for bit where their arithmetic is the same.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SMOKE_BUILD_TESTS "Build the GoogleTest suite" ON)
# x86-64-v2 (SSE4.2, from 2009 on) lets std::floor and friends compile to single instructions:
# about 1.5x on both CPU backends. It adds no FMA, so results do not change.
option(SMOKE_X86_64_V2 "Compile for x86-64-v2 on x86-64 machines" ON)
if(SMOKE_X86_64_V2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=x86-64-v2)
endif()
option(SMOKE_BUILD_BENCH "Build the benchmarks under bench/" ON)

# Sanitizers for every target of the tree (scripts/sanitize.sh builds and runs them; the
# suppression files and the reasons for each entry are in tests/sanitizers/). A comma list of
# address, undefined, leak, thread; address and thread exclude each other. UB aborts the test.
set(SMOKE_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined | thread | empty")
if(SMOKE_SANITIZE)
  string(REPLACE "," ";" smoke_sanitizers "${SMOKE_SANITIZE}")
  foreach(sanitizer IN LISTS smoke_sanitizers)
    if(NOT sanitizer MATCHES "^(address|undefined|leak|thread)$")
      message(FATAL_ERROR "SMOKE_SANITIZE: unknown sanitizer '${sanitizer}' in '${SMOKE_SANITIZE}' "
                          "(expected a comma list of address, undefined, leak, thread)")
    endif()
  endforeach()
  if("thread" IN_LIST smoke_sanitizers AND "address" IN_LIST smoke_sanitizers)
    message(FATAL_ERROR "SMOKE_SANITIZE: address and thread cannot be combined")
  endif()
  add_compile_options(-fsanitize=${SMOKE_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${SMOKE_SANITIZE})
  if("undefined" IN_LIST smoke_sanitizers)
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()

find_package(Threads REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(Protobuf CONFIG QUIET)
if(NOT Protobuf_FOUND)
  find_package(Protobuf REQUIRED)
endif()
find_package(gRPC CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)

# Warnings for our own code; -Werror so that they stay at zero. Generated code is exempt.
add_library(smoke_warnings INTERFACE)
target_compile_options(smoke_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Wunused -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2
  -Wimplicit-fallthrough -Werror)

# TSan: Debian's Abseil (and so gRPC's locks, which are absl::Mutex) is not built with TSan, so
# TSan would not see absl::Mutex and would report races on data it guards. Every target links
# first to this small library, which defines the out-of-line absl::Mutex / CondVar /
# Notification functions, tells TSan what each does and forwards to Abseil's; the dynamic
# linker binds Abseil's callers (ours, gRPC's, Abseil's own) to it. See the file's contract and
# tests/sanitizers/README.md.
if(SMOKE_SANITIZE AND "thread" IN_LIST smoke_sanitizers)
  add_library(smoke_tsan_absl_annotations SHARED tests/sanitizers/tsan_absl_annotations.cc)
  target_link_libraries(smoke_tsan_absl_annotations PRIVATE absl::synchronization absl::time
    ${CMAKE_DL_LIBS} smoke_warnings)
  # For the targets created from here on; first on their link lines, so loaded before Abseil.
  link_libraries(smoke_tsan_absl_annotations)
endif()

include(CTest)

add_subdirectory(proto)
add_subdirectory(shaders)
add_subdirectory(gl)
add_subdirectory(image)
add_subdirectory(rng)
add_subdirectory(codec)
add_subdirectory(server)
add_subdirectory(client)
if(SMOKE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(SMOKE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
