# The fuzzers: a standalone project, built with clang and libFuzzer by run_fuzzers.sh
#   cmake -S tests/fuzz -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++
# It builds the modules the fuzzers reach from this checkout with the sanitizers (and coverage
# for libFuzzer): one fuzzer per codec decoder, scenario_fuzzer (loader, validator, simulation),
# mesh_import_fuzzer (a room's mesh through assimp and the voxeliser), request_fuzzer (request
# validation and the service), and make_fuzz_seeds, which writes the seed corpora
# (docs/reliability.md).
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

# What the main project's smoke_warnings holds, for the code built here. The modules of the main
# tree get it as warnings only: their -Werror is the main (GCC) build's, and clang warns about
# things GCC does not (-Wdouble-promotion on a float initialising a double), which must not stop
# the fuzz build. The fuzzers' own sources (smoke_fuzz_support) keep -Werror.
set(SMOKE_WARNING_FLAGS
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused
  -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
add_library(smoke_warnings INTERFACE)
target_compile_options(smoke_warnings INTERFACE ${SMOKE_WARNING_FLAGS})
add_library(smoke_fuzz_warnings INTERFACE)
target_compile_options(smoke_fuzz_warnings INTERFACE ${SMOKE_WARNING_FLAGS} -Werror)

# Everything below is instrumented: address and undefined-behaviour sanitizers (UB aborts), and
# libFuzzer's coverage. Only the fuzzers link libFuzzer itself.
set(SMOKE_SANITIZE address,undefined)
add_compile_options(-fsanitize=fuzzer-no-link,${SMOKE_SANITIZE} -fno-sanitize-recover=all
                    -fno-omit-frame-pointer)
add_link_options(-fsanitize=${SMOKE_SANITIZE})

add_subdirectory(${SMOKE_ROOT}/proto proto)
add_subdirectory(${SMOKE_ROOT}/rng rng)
add_subdirectory(${SMOKE_ROOT}/codec codec)

# The scenario and request fuzzers reach the loader, the validator, the simulation and the
# service, so their modules are built here too (only what a fuzzer links: EXCLUDE_FROM_ALL).
# Their CMake files name ${PROJECT_SOURCE_DIR} as the include root, which here is tests/fuzz;
# the directory-wide include gives them the repository root as well.
include_directories(${SMOKE_ROOT})
add_subdirectory(${SMOKE_ROOT}/shaders shaders EXCLUDE_FROM_ALL)
add_subdirectory(${SMOKE_ROOT}/gl gl EXCLUDE_FROM_ALL)
add_subdirectory(${SMOKE_ROOT}/server/clock clock EXCLUDE_FROM_ALL)
add_subdirectory(${SMOKE_ROOT}/server/physics physics EXCLUDE_FROM_ALL)
add_subdirectory(${SMOKE_ROOT}/server/sim sim EXCLUDE_FROM_ALL)
add_subdirectory(${SMOKE_ROOT}/server/gpu gpu EXCLUDE_FROM_ALL)
add_subdirectory(${SMOKE_ROOT}/server/backends backends EXCLUDE_FROM_ALL)
add_subdirectory(${SMOKE_ROOT}/server/scenario scenario EXCLUDE_FROM_ALL)
add_subdirectory(${SMOKE_ROOT}/server/service service EXCLUDE_FROM_ALL)

add_library(smoke_fuzz_support INTERFACE)
target_include_directories(smoke_fuzz_support INTERFACE ${SMOKE_ROOT})
target_link_libraries(smoke_fuzz_support INTERFACE smoke_codec smoke_fuzz_warnings)

foreach(fuzzer grid_decoder particle_decoder frame_decoder)
  add_executable(${fuzzer}_fuzzer ${fuzzer}_fuzzer.cc)
  target_link_libraries(${fuzzer}_fuzzer PRIVATE smoke_fuzz_support)
  target_link_options(${fuzzer}_fuzzer PRIVATE -fsanitize=fuzzer)
endforeach()

# scenario_fuzzer: textproto and binary scenarios through the loader, the validator and, for the
# small valid ones, a few simulation steps.
add_executable(scenario_fuzzer scenario_fuzzer.cc)
target_link_libraries(scenario_fuzzer PRIVATE smoke_fuzz_support smoke_scenario smoke_sim)
target_link_options(scenario_fuzzer PRIVATE -fsanitize=fuzzer)

# mesh_import_fuzzer: mesh bytes (obj, gltf, fbx) as room.mesh.data through ResolveMesh on a
# small room. assimp is Debian's build, not instrumented.
add_executable(mesh_import_fuzzer mesh_import_fuzzer.cc)
target_link_libraries(mesh_import_fuzzer PRIVATE smoke_fuzz_support smoke_scenario smoke_sim)
target_link_options(mesh_import_fuzzer PRIVATE -fsanitize=fuzzer)

# request_fuzzer: SmokeService requests through request validation and a real in-process
# smoke-server on a loopback port.
add_executable(request_fuzzer request_fuzzer.cc)
target_link_libraries(request_fuzzer PRIVATE smoke_fuzz_support smoke_service smoke_scenario)
target_link_options(request_fuzzer PRIVATE -fsanitize=fuzzer)

add_executable(make_fuzz_seeds make_fuzz_seeds.cc)
target_link_libraries(make_fuzz_seeds PRIVATE smoke_fuzz_support)
