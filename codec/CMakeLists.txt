# smoke_codec: the wire codec shared by the server (encode once per setting) and the clients
# (decode): density grids and particle batches to and from the smoke.v1 Frame messages.
# GLOBAL: the codec tests and fuzzers build zstd frames of their own.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)

add_library(smoke_codec STATIC
  field_codec.cc
  frame_codec.cc
  grid_codec.cc
  particle_codec.cc
  particle_subset.cc
  stream_level.cc
  zstd_block.cc
)
# The repository root, whichever project includes this directory (the fuzz build is its own).
target_include_directories(smoke_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
# Its headers use C++20 (defaulted comparisons), so whoever includes them needs it too.
target_compile_features(smoke_codec PUBLIC cxx_std_20)
target_link_libraries(smoke_codec
  PUBLIC smoke_proto absl::status absl::statusor absl::strings absl::span
  PRIVATE smoke_rng smoke_warnings PkgConfig::ZSTD)
