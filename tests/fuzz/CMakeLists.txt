# The codec fuzzers: a standalone project, built with clang and libFuzzer by run_fuzzers.sh
#   cmake -S tests/fuzz -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++
# It builds smoke_proto and smoke_codec from this checkout with the sanitizers (and coverage for
# libFuzzer), one fuzzer per decoder, and make_fuzz_seeds, which writes the seed corpora.
cmake_minimum_required(VERSION 3.25)
if(DEFINED PROJECT_NAME)
  message(FATAL_ERROR "tests/fuzz is its own project: build it with tests/fuzz/run_fuzzers.sh")
endif()
project(smoke_fuzz LANGUAGES CXX)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzzers need clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(SMOKE_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)

find_package(Threads REQUIRED)
find_package(absl CONFIG REQUIRED)
find_package(Protobuf CONFIG QUIET)
if(NOT Protobuf_FOUND)
  find_package(Protobuf REQUIRED)
endif()
find_package(gRPC CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)

# What the main project's smoke_warnings holds, for the code built here.
add_library(smoke_warnings INTERFACE)
target_compile_options(smoke_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused
  -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough
  -Werror)

# Everything below is instrumented: address and undefined-behaviour sanitizers (UB aborts), and
# libFuzzer's coverage. Only the fuzzers link libFuzzer itself.
set(SMOKE_SANITIZE address,undefined)
add_compile_options(-fsanitize=fuzzer-no-link,${SMOKE_SANITIZE} -fno-sanitize-recover=all
                    -fno-omit-frame-pointer)
add_link_options(-fsanitize=${SMOKE_SANITIZE})

add_subdirectory(${SMOKE_ROOT}/proto proto)
add_subdirectory(${SMOKE_ROOT}/codec codec)

add_library(smoke_fuzz_support INTERFACE)
target_include_directories(smoke_fuzz_support INTERFACE ${SMOKE_ROOT})
target_link_libraries(smoke_fuzz_support INTERFACE smoke_codec smoke_warnings)

foreach(fuzzer grid_decoder particle_decoder frame_decoder)
  add_executable(${fuzzer}_fuzzer ${fuzzer}_fuzzer.cc)
  target_link_libraries(${fuzzer}_fuzzer PRIVATE smoke_fuzz_support)
  target_link_options(${fuzzer}_fuzzer PRIVATE -fsanitize=fuzzer)
endforeach()

add_executable(make_fuzz_seeds make_fuzz_seeds.cc)
target_link_libraries(make_fuzz_seeds PRIVATE smoke_fuzz_support)
