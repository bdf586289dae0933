# smoke_image: 8-bit rasters and PNG encoding (libspng), shared by the server's reports
# (server/report, bench/) and the client's renderer (client/render). A leaf: nothing of ours.
add_library(smoke_image STATIC png_encoder.cc)
target_include_directories(smoke_image PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_image
  PUBLIC absl::status absl::statusor absl::span
  PRIVATE PkgConfig::SPNG absl::strings smoke_warnings)
