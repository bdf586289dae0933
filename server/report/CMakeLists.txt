# smoke_report: run outputs for people: CSV tables and PNG plots of the simulation's results
# (rasters and PNG encoding from smoke_image).
add_library(smoke_report STATIC
  color_map.cc
  csv_writer.cc
  line_chart.cc
  pixel_font.cc
  png_plot.cc
)
target_include_directories(smoke_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(smoke_report
  PUBLIC smoke_sim smoke_image absl::status absl::statusor absl::strings
  PRIVATE absl::str_format smoke_warnings)
