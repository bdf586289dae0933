# bench_codec: rate-distortion table (and --csv / --png) of the wire codec on frames recorded
# from the example scenarios. A program, not a test.
add_executable(bench_codec bench_codec.cc)
target_link_libraries(bench_codec PRIVATE smoke_codec smoke_scenario smoke_sim smoke_report
  absl::flags absl::flags_parse absl::flags_usage absl::str_format smoke_warnings)
# The scenarios are found from the source tree, never relative to the working directory.
target_compile_definitions(bench_codec PRIVATE SMOKE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
